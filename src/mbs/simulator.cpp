// Simulator: one run at one speed — initial state, integration, sampling, summary.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "bevelsim/mbs.hpp"
#include "integrator.hpp"
#include "model.hpp"

namespace bevelsim::mbs {

struct Simulator::Impl {
  const Scenario& scenario;
  MeshPlugin mesh;
  double kin_pinion = 1.0;  // pinion speed per unit driver speed
  std::vector<double> final_state;
  double final_driver_angle = 0.0;  // the driver's reference angle at the end of the last run
  std::size_t dofs = 0;
  Impl(const Scenario& s, const std::filesystem::path& plugin) : scenario(s), mesh(s.mesh, plugin) {
    Model unit(s, mesh, 1.0);
    kin_pinion = unit.pinion_speed();
    dofs = static_cast<std::size_t>(unit.ng());
  }
};

Simulator::Simulator(const Scenario& scenario, const std::filesystem::path& default_plugin)
    : impl_(std::make_unique<Impl>(scenario, default_plugin)) {}
Simulator::~Simulator() = default;
const std::vector<double>& Simulator::final_state() const { return impl_->final_state; }
std::size_t Simulator::degrees_of_freedom() const { return impl_->dofs; }
const MeshPlugin& Simulator::mesh() const { return impl_->mesh; }

std::array<double, 5> order_amplitudes(const std::vector<double>& x, int periods) {
  std::array<double, 5> a{};
  const std::size_t n = x.size();
  if (n == 0 || periods <= 0) return a;
  for (int k = 1; k <= 5; ++k) {
    double re = 0, im = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double arg = 2.0 * std::numbers::pi * k * periods * static_cast<double>(j) / static_cast<double>(n);
      re += x[j] * std::cos(arg);
      im += x[j] * std::sin(arg);
    }
    a[static_cast<std::size_t>(k - 1)] = 2.0 * std::hypot(re, im) / static_cast<double>(n);
  }
  return a;
}

RunResult Simulator::run(const SimulationOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Scenario& sc = impl_->scenario;
  double driver_speed = sc.driver.speed;
  if (opt.pinion_speed > 0) driver_speed = opt.pinion_speed / impl_->kin_pinion;
  // A continued run (sweeps) starts where the last one ended: the same deviations from the rigid
  // motion, the reference angle less whole pinion pitches (same rolling position and deflections).
  double angle0 = 0.0;
  std::vector<double> y_cont;
  if (opt.start_from && !opt.initial_state.empty()) {
    const Model unit(sc, impl_->mesh, driver_speed);
    y_cont = opt.initial_state;
    const double pitch = unit.pitch_of_driver();
    angle0 = impl_->final_driver_angle - std::floor(impl_->final_driver_angle / pitch) * pitch;
  }
  const Model model(sc, impl_->mesh, driver_speed, angle0);
  const double wp = model.pinion_speed();
  if (!(std::abs(wp) > 0)) throw InputError(sc.driver.where, "driver.speed", "0", "the pinion does not turn", "> 0 rpm");
  const double Tm = 2.0 * std::numbers::pi / (impl_->mesh.teeth_pinion() * std::abs(wp));

  double settle = 0, keep = 0;
  if (sc.sweep) {
    settle = sc.sweep->settle_mesh_periods;
    keep = sc.sweep->keep_mesh_periods;
  } else {
    const double total = sc.duration / Tm;
    keep = std::clamp(std::floor(0.5 * total), 1.0, 200.0);
    settle = total - keep;
  }
  if (opt.settle_periods >= 0) settle = opt.settle_periods;
  if (opt.keep_periods >= 0) keep = opt.keep_periods;
  settle = std::max(0.0, std::floor(settle));
  const int nkeep = std::max(1, static_cast<int>(keep));
  const long spp = std::lround(sc.output.samples_per_mesh_period);
  const double dt = Tm / static_cast<double>(spp);
  const long k_keep = static_cast<long>(settle) * spp, k_end = k_keep + nkeep * spp;
  const long k0 = sc.sweep ? k_keep : 0;  // sweeps write only the steady part

  std::vector<double> y0;
  if (!y_cont.empty() && static_cast<int>(y_cont.size()) == model.n()) y0 = y_cont;
  else y0 = sc.static_equilibrium ? model.equilibrium() : model.kinematic_state();

  IntegratorOptions io;
  io.rtol = sc.solver.rtol;
  io.atol = sc.solver.atol;
  // rates: atol times the mesh circular frequency, the frequency of the excitation. With one atol
  // for both, a rate deviation that passes zero every mesh period (its relative tolerance vanishing
  // there) forced error-test failures and 25 % more steps (bench_mbs).
  io.rate_scale = 2.0 * std::numbers::pi / Tm;
  // work integrals: atol times the driver's torque at the start, the work a deflection of atol does;
  // 1e-9 J (what the quadratures had) held the mesh work, which swings about zero, so tight that it
  // set the step (bench_mbs at rtol 1e-6: 102 steps a mesh period instead of 61)
  io.work_atol = sc.solver.atol * std::max(1.0, std::abs(model.outputs(0.0, y0.data()).driver_torque));
  io.max_step = sc.solver.max_step > 0 ? sc.solver.max_step : 0.25 * Tm;  // resolve the mesh period
  io.analytic_jacobian = sc.solver.analytic_jacobian;
  io.sparse = sc.solver.linear_solver == "klu";
  Integrator integ(model, y0, 0.0, io);

  RunResult r;
  r.pinion_speed = wp;
  r.mesh_period = Tm;
  r.pose = model.pose();
  for (const auto& b : sc.bodies) r.body_names.push_back(b.name);
  r.angle.assign(sc.bodies.size(), {});
  r.speed.assign(sc.bodies.size(), {});
  r.energy_start = model.energy(0.0, y0.data());

  std::vector<double> kept_te;
  double force_sum = 0, force_peak = 0;
  long kept_n = 0;
  auto record = [&](double t, const std::vector<double>& y, bool in_keep) {
    const Model::Outputs& o = model.outputs(t, y.data());
    const Eigen::VectorXd& q = o.q;
    const Eigen::VectorXd& qd = o.qd;
    r.time.push_back(t);
    for (std::size_t b = 0; b < sc.bodies.size(); ++b) {
      r.angle[b].push_back(q[static_cast<Eigen::Index>(b)]);
      r.speed[b].push_back(qd[static_cast<Eigen::Index>(b)]);
    }
    r.te_total.push_back(o.mesh.te_total);
    r.te_load_free.push_back(o.mesh.te_load_free);
    r.te_loaded.push_back(o.mesh.te_loaded);
    r.driver_torque.push_back(o.driver_torque);
    r.mesh_wrench.push_back(o.mesh.wrench_gear);
    r.pose_history.push_back(o.pose);
    if (in_keep) {
      kept_te.push_back(o.mesh.te_total);
      const double f = std::hypot(o.mesh.wrench_gear[0], o.mesh.wrench_gear[1], o.mesh.wrench_gear[2]);
      force_sum += f;
      force_peak = std::max(force_peak, f);
      ++kept_n;
    }
  };
  // summary over the kept periods (nkeep · spp samples, uniformly spaced)
  auto summarize = [&] {
    if (!kept_te.empty()) {
      double mn = kept_te[0], mx = kept_te[0], sum = 0;
      for (double v : kept_te) {
        mn = std::min(mn, v);
        mx = std::max(mx, v);
        sum += v;
      }
      r.te_mean = sum / static_cast<double>(kept_te.size());
      r.te_peak_to_peak = mx - mn;
      r.te_orders = order_amplitudes(kept_te, nkeep);
      r.static_mesh_force = force_sum / static_cast<double>(kept_n);
      r.peak_mesh_force = force_peak;
      r.dynamic_factor = r.static_mesh_force > 0 ? force_peak / r.static_mesh_force : 0.0;
      // steady state: both halves of the kept window show the same mean and ripple (1 % of the ripple)
      const std::size_t h = kept_te.size() / 2;
      auto stats = [&](std::size_t a, std::size_t b) {
        double lo = kept_te[a], hi = kept_te[a], s = 0;
        for (std::size_t j = a; j < b; ++j) {
          lo = std::min(lo, kept_te[j]);
          hi = std::max(hi, kept_te[j]);
          s += kept_te[j];
        }
        return std::array<double, 2>{s / static_cast<double>(b - a), hi - lo};
      };
      if (h > 0) {
        const auto s1 = stats(0, h), s2 = stats(h, 2 * h);
        const double ref = std::max({r.te_peak_to_peak, 1e-3 * std::abs(r.te_mean), 1e-15});
        r.steady = std::abs(s1[0] - s2[0]) < 0.01 * ref && std::abs(s1[1] - s2[1]) < 0.01 * ref;
      }
    }
  };
  // Sweeps run each speed until steady: while the kept window is not steady, the settling is
  // extended by one more window, up to max_mesh_periods.
  const long k_max = sc.sweep ? static_cast<long>(sc.sweep->max_mesh_periods > 0 ? sc.sweep->max_mesh_periods
                                                                                : settle + 6 * nkeep) * spp
                              : k_end;
  long ks = k_keep, ke = k_end, kb = k0;
  for (;;) {
    {  // the histories' final size: no reallocation and copying while sampling
      const auto ns = static_cast<std::size_t>(ke - kb + 1);
      r.time.reserve(ns);
      for (auto& v : r.angle) v.reserve(ns);
      for (auto& v : r.speed) v.reserve(ns);
      r.te_total.reserve(ns);
      r.te_load_free.reserve(ns);
      r.te_loaded.reserve(ns);
      r.driver_torque.reserve(ns);
      r.mesh_wrench.reserve(ns);
      r.pose_history.reserve(ns);
      kept_te.reserve(static_cast<std::size_t>(ke - ks));
    }
    for (long k = kb; k <= ke; ++k) {
      const double t = static_cast<double>(k) * dt;
      if (t > integ.time()) integ.advance_to(t);
      record(t, integ.state(), k >= ks && k < ke);
      if (opt.progress && k % 512 == 0) opt.progress(static_cast<double>(k) / static_cast<double>(ke));
    }
    summarize();
    if (!sc.sweep || r.steady || ke + nkeep * spp > k_max) break;
    // discard the window and keep the next one
    r.time.clear();
    for (auto& v : r.angle) v.clear();
    for (auto& v : r.speed) v.clear();
    r.te_total.clear();
    r.te_load_free.clear();
    r.te_loaded.clear();
    r.driver_torque.clear();
    r.mesh_wrench.clear();
    r.pose_history.clear();
    kept_te.clear();
    force_sum = force_peak = 0;
    kept_n = 0;
    kb = ks = ke;
    ke = ks + nkeep * spp;
  }
  r.settle_periods = static_cast<double>(ks) / static_cast<double>(spp);
  const std::array<double, 4> w = integ.work();
  r.work_in = w[0];
  r.work_out = w[1];
  r.dissipated = w[2];
  r.mesh_work = w[3];
  r.energy_end = model.energy(integ.time(), integ.state().data());
  r.steps = integ.steps();
  r.rhs_evals = integ.rhs_evals();
  r.jac_evals = integ.jac_evals();
  r.solver_statistics = integ.statistics();

  impl_->final_state = integ.state();
  impl_->final_driver_angle = model.driver_angle(integ.time());
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (opt.progress) opt.progress(1.0);
  return r;
}

}  // namespace bevelsim::mbs
