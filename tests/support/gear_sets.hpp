// Bundled gear sets prepared for the flank-stage tests.
#pragma once

#include <string>

#include "bevelsim/gearset.hpp"

namespace bevelsim::test {

/// A bundled example (data/examples/<file>) with every cutter and machine setting taken out, so that the
/// flank stage derives them all, and no modifications: a conjugate pair for a = 0 (docs/flanks.md).
inline GearSet derived_example(const char* file) {
  GearSet g = load_gear_set(std::string(BEVELSIM_SOURCE_DIR) + "/data/examples/" + file);
  g.pinion.cutter.reset();
  g.gear.cutter.reset();
  g.pinion.machine.reset();
  g.pinion.coast_machine.reset();
  g.gear.machine.reset();
  g.modifications.clear();
  return g;
}

}  // namespace bevelsim::test
