// mbs_host's engine on the paper's drivetrain (data/scenarios/paper_drivetrain_500rpm.toml at
// 3000 min^-1, one simulated second, the synthetic hypoid diagram): wall time, real-time factor,
// CVODE steps and right-hand sides per mesh period, and the TE amplitudes of mesh orders 1 and 2, for
// rtol 1e-3 (atol 1e-8 rad), 1e-4 and 1e-6: the accuracy each tolerance buys, measured in the same run.
// Run: build/release/bin/bench_mbs --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bevelsim/mbs.hpp"

namespace fs = std::filesystem;

static void paper_drivetrain_3000rpm(benchmark::State& state) {
  const fs::path src = fs::path(BEVELSIM_SOURCE_DIR) / "data/scenarios";
  std::ifstream in(src / "paper_drivetrain_500rpm.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  auto replace = [&](const std::string& a, const std::string& b) { text.replace(text.find(a), a.size(), b); };
  replace("speed = \"500 rpm\"", "speed = \"3000 rpm\"");
  replace("duration = \"0.5 s\"", "duration = \"1 s\"");
  // rtol 1e-(range); at 1e-3 also atol 1e-8 rad (the TE ripple is ~1e-5 rad): the engineering setting
  const int k = static_cast<int>(state.range(0));
  replace("rtol = 1e-6", "rtol = 1e-" + std::to_string(k));
  if (k <= 3) replace("atol = 1e-9", "atol = 1e-8");
  // the scenario goes to the temporary folder, not into the source tree
  const fs::path f = fs::temp_directory_path() / ("bevelsim-bench-mbs-3000rpm-1e-" + std::to_string(k) + ".toml");
  fs::create_directories(f.parent_path());
  // the scenario refers to its diagram by a relative path: point it at the bundled file
  replace("diagram = \"hypoid_axle_synthetic.h5\"", "diagram = \"" + (src / "hypoid_axle_synthetic.h5").string() + "\"");
  std::ofstream(f) << text;
  const bevelsim::Scenario sc = bevelsim::load_scenario(f);
  fs::remove(f);
  bevelsim::mbs::Simulator sim(sc, BEVELSIM_MESH_PLUGIN);
  bevelsim::mbs::RunResult r;
  for (auto _ : state) {
    r = sim.run({});
    benchmark::DoNotOptimize(r.te_mean);
  }
  const double periods = 1.0 / r.mesh_period;
  state.counters["steps_per_mesh_period"] = static_cast<double>(r.steps) / periods;
  state.counters["rhs_per_mesh_period"] = static_cast<double>(r.rhs_evals) / periods;
  // accuracy at this tolerance: compare the TE amplitudes of mesh orders 1 and 2 between the rows
  state.counters["te_order1_urad"] = r.te_orders[0] * 1e6;
  state.counters["te_order2_urad"] = r.te_orders[1] * 1e6;
  state.counters["x_real_time"] =
      benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);  // simulated seconds per second
}
BENCHMARK(paper_drivetrain_3000rpm)->Arg(3)->Arg(4)->Arg(6)->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();
