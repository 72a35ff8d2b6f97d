// SPDX-License-Identifier: MIT
// bvs_evaluate() on a realistic table: 64 φ × 32 TEuL × 5 × 5 × 5 × 5 pose nodes in the spring
// diagram (the damping diagram 64 × 32 × 3 rates, pose-independent), drive and coast flanks.
// Per call, with and without the Jacobian, multilinear and cubic; items_per_second is calls per
// second on one core. Quote the medians of the repetitions.
//   usage: bench_mesh_force --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
//          [--benchmark_filter=...]   (writes a ~90 MB file to $TMPDIR once)
// (the repetitions are the command line's, not fixed here: a count fixed in the code overrides it)
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include "bevelsim/diagram.hpp"
#include "bevelsim/mesh_force.h"

namespace dg = bevelsim::diagram;

namespace {

std::string diagram_file() {
  static const std::string path = [] {
    const auto p = std::filesystem::temp_directory_path() / "bevelsim_bench_mesh_force_v1.h5";
    if (!std::filesystem::exists(p)) {
      dg::SyntheticParams s;
      s.stiffness_harmonics = {{0.1, 0.3}, {0.02, 1.0}};
      s.te_harmonics = {{2e-5, 0.5}, {4e-6, 0.2}};
      s.te_per_pose = {0.5, -0.3, 0.2, 0.01};
      s.progression = 2000;
      s.damping = 2000;
      s.friction = 0.05;
      s.coast = true;
      s.line_of_action_per_pose = {dg::Vec3{0, 100, 0}, dg::Vec3{50, 0, 0}, dg::Vec3{0, 0, -80}, dg::Vec3{0.5, 0, 0}};
      s.n_phi = 64;
      s.n_te = 32;
      s.n_rate = 3;
      s.n_pose = {5, 5, 5, 5};
      s.pose_min = {-1e-4, -1e-4, -1e-4, -1e-3};
      s.pose_max = {1e-4, 1e-4, 1e-4, 1e-3};
      s.damping_full_pose = false;
      const std::string tmp = p.string() + ".part" + std::to_string(::getpid());
      dg::write(dg::SyntheticModel(s).tabulate("bench_mesh_force"), tmp);
      std::filesystem::rename(tmp, p);
    }
    return p.string();
  }();
  return path;
}

void BM_Evaluate(benchmark::State& state) {
  const bool with_jac = state.range(0) != 0;
  bvs_options o;
  bvs_options_init(&o);
  o.interpolation = static_cast<int32_t>(state.range(1));
  bvs_instance* inst = nullptr;
  if (bvs_create(diagram_file().c_str(), &o, &inst) != BVS_OK) {
    state.SkipWithError(bvs_last_error(inst));
    bvs_destroy(&inst);
    return;
  }
  bvs_info info{};
  info.size = sizeof info;
  bvs_get_info(inst, &info);
  // 4096 states in drive contact, inside the pose range. pattern 0: a host's trajectory (φP
  // advancing 3 mrad a step, 300 rad/s at 10 µs steps; the pose drifting slowly), so that
  // consecutive calls touch neighbouring nodes (the load varying slowly too); pattern 1: random points over 50 pitches, every
  // call a cache miss in the 60 MB table (the worst case).
  const bool random = state.range(2) != 0;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<bvs_input> in(4096);
  for (std::size_t n = 0; n < in.size(); ++n) {
    bvs_input& x = in[n];
    x = {};
    x.size = sizeof x;
    const double phi = random ? 50 * info.pitch * u(rng) : 3e-3 * static_cast<double>(n);
    x.x[BVS_X_PHI_PINION] = phi;
    const double load = random ? 0.1 + 0.8 * u(rng) : 0.5 + 0.3 * std::sin(2e-3 * static_cast<double>(n));
    x.x[BVS_X_PHI_GEAR] = phi / info.ratio - info.te_loaded_max * load;
    x.x[BVS_X_OMEGA_PINION] = 300;
    x.x[BVS_X_OMEGA_GEAR] = 300 / info.ratio + 0.5 * (random ? u(rng) - 0.5 : 0.3 * std::sin(1e-2 * static_cast<double>(n)));
    for (int k = 0; k < 4; ++k) {
      const double c = random ? u(rng) : 0.5 + 0.4 * std::sin(1e-3 * static_cast<double>(n) * (k + 1));
      x.x[BVS_X_V + k] = info.pose_min[k] + (info.pose_max[k] - info.pose_min[k]) * c;
    }
  }
  bvs_output out{};
  out.size = sizeof out;
  double jac[BVS_NY * BVS_NX];
  std::size_t k = 0;
  for (auto _ : state) {
    const int32_t st = bvs_evaluate(inst, &in[k], &out, with_jac ? jac : nullptr, with_jac ? BVS_NY * BVS_NX : 0);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(out.y[11]);
    k = (k + 1) & 4095;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  bvs_destroy(&inst);
}

}  // namespace

BENCHMARK(BM_Evaluate)
    ->ArgNames({"jacobian", "order", "random"})
    ->ArgsProduct({{0, 1}, {BVS_INTERP_LINEAR, BVS_INTERP_CUBIC}, {0, 1}});

BENCHMARK_MAIN();
