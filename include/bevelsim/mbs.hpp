// bevelsim — the drivetrain simulator behind mbs_host: a torsional multibody model of the
// drivetrain around a bevel set, with the tooth mesh from the mesh-force plugin (loaded with
// dlopen through its public C ABI, as any outside host would), integrated with CVODE (BDF).
//
// Model (AGMA 07FTM17, "Dynamic Simulation"): rigid bodies rotating about their axes, torsional
// couplings (stiffness, damping, backlash), an open differential (housing angle θh and
// differential angle θd: left = θh + θd, right = θh − θd), drivers, loads and the tooth mesh as the
// only element with parametric excitation. Angles in rad, positive in the driving sense; SI units.
//
//   generalised coordinates g  →  body angles q = T g + s(t)   (s: the prescribed driver angle)
//   M g̈ = Tᵀ τ(t, q, q̇),   M = Tᵀ J T  (constant, factorised once)
//
// The mesh torques are the moments of the plugin's output about the pinion and gear axes; their
// partial derivatives come from the plugin's analytic Jacobian, so CVODE's Newton iteration uses
// an exact Jacobian (dense, or sparse with KLU).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bevelsim/scenario.hpp"

struct bvs_instance;  // include/bevelsim/mesh_force.h

namespace bevelsim::mbs {

/// The mesh-force plugin library, loaded with dlopen, and one instance on a diagram file.
/// Throws InputError (at the scenario's plugin/diagram key) when the library or file cannot be
/// loaded or does not match.
class MeshPlugin {
 public:
  struct Torques {
    double pinion = 0.0, gear = 0.0;  ///< N·m about the rotation axes, in the driving sense
    /// ∂τ/∂(φP, φG, ωP, ωG, V, H, G, α): [0] pinion row, [1] gear row
    std::array<std::array<double, 8>, 2> d{};
    /// Generalised forces of the mesh in the pose directions (virtual work of the pinion's and
    /// gear's wrench for δV, δH, δG, δα) and, with the Jacobian, their partials ∂Q_k/∂x_j.
    std::array<double, 4> pose_force{};
    std::array<std::array<double, 8>, 4> d_pose_force{};
    double te_total = 0.0, te_load_free = 0.0, te_loaded = 0.0, te_rate = 0.0;
    std::array<double, 6> wrench_gear{};  ///< F, M on the gear (assembly frame, about O_G)
    int contact = 0;
    std::uint32_t flags = 0;
    int status = 0;
  };

  MeshPlugin(const Scenario::Mesh& mesh, const std::filesystem::path& default_library);
  ~MeshPlugin();
  MeshPlugin(const MeshPlugin&) = delete;
  MeshPlugin& operator=(const MeshPlugin&) = delete;

  /// Evaluates the mesh; with_jacobian fills Torques::d. A plugin error throws NumericalError
  /// naming the state; a Discard status is returned in Torques::status (> 0) for the caller.
  Torques evaluate(double phi_p, double phi_g, double omega_p, double omega_g,
                   const std::array<double, 4>& pose, bool with_jacobian) const;

  int teeth_pinion() const noexcept { return z1_; }
  int teeth_gear() const noexcept { return z2_; }
  double ratio() const noexcept { return ratio_; }  ///< z2/z1
  double te_loaded_max() const noexcept { return te_max_; }
  std::string library_path() const { return library_; }

 private:
  struct Api;
  std::unique_ptr<Api> api_;
  void* handle_ = nullptr;
  bvs_instance* instance_ = nullptr;
  std::string library_;
  int z1_ = 0, z2_ = 0;
  double ratio_ = 1.0, shaft_angle_ = 0.0, te_max_ = 0.0;
  double sin_shaft_ = 0.0, cos_shaft_ = 1.0;  ///< of the shaft angle Σ (evaluate, at α = 0)
  std::array<double, 3> axis_gear_{};  ///< the gear's axis line (z); the pinion's turns with α
  /// orientation of the drive senses along the axis lines (from the file's rotation axes)
  double sign_pinion_ = 1.0, sign_gear_ = 1.0;
};

/// Time histories of one run (uniformly sampled) and its summary.
struct RunResult {
  double pinion_speed = 0.0;  ///< nominal, rad/s
  std::vector<std::string> body_names;
  std::vector<double> time;
  std::vector<std::vector<double>> angle, speed;  ///< [body][sample]
  std::vector<double> te_total, te_load_free, te_loaded, driver_torque;
  std::vector<std::array<double, 6>> mesh_wrench;  ///< F, M on the gear
  std::vector<std::array<double, 4>> pose_history; ///< V, H, G, α (elastic supports move them)
  std::array<double, 4> pose{};  ///< mounting pose
  // energy accounting over the run, J
  double work_in = 0.0, work_out = 0.0, dissipated = 0.0;
  double energy_start = 0.0, energy_end = 0.0;  ///< kinetic + elastic of the couplings (not the mesh)
  double mesh_work = 0.0;  ///< ∫ (τP ωP + τG ωG) dt: work done on the bodies by the mesh
  // summary over the kept mesh periods
  double te_mean = 0.0, te_peak_to_peak = 0.0;
  std::array<double, 5> te_orders{};  ///< amplitudes of mesh orders 1..5, rad
  double static_mesh_force = 0.0, peak_mesh_force = 0.0, dynamic_factor = 0.0;
  bool steady = false;         ///< the last two halves of the kept periods agree to 1 %
  long steps = 0, rhs_evals = 0, jac_evals = 0;
  std::string solver_statistics;
  double mesh_period = 0.0;    ///< s
  double settle_periods = 0.0; ///< mesh periods before the kept window (sweeps extend it until steady)
  double wall_seconds = 0.0;
};

struct SimulationOptions {
  double pinion_speed = -1.0;  ///< override of the driver's speed (sweeps); < 0: the scenario's
  double settle_periods = -1;  ///< mesh periods discarded before keeping; < 0: scenario / defaults
  double keep_periods = -1;
  bool start_from = false;     ///< continue from `initial_state` (sweeps) instead of equilibrium
  std::vector<double> initial_state;
  std::function<void(double fraction)> progress;  ///< called now and then
};

class Simulator {
 public:
  /// Builds the model; loads the plugin (default library: libbevelsim_mesh.so beside the executable).
  Simulator(const Scenario& scenario, const std::filesystem::path& default_plugin);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  RunResult run(const SimulationOptions& options);
  /// The state at the end of the last run (to start the next speed of a sweep from it).
  const std::vector<double>& final_state() const;
  std::size_t degrees_of_freedom() const;
  const MeshPlugin& mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a run (or a sweep: one group per speed plus a summary table) to HDF5 or CSV, through a
/// temporary name renamed when complete.
void write_results(const std::filesystem::path& out, const Scenario& scenario,
                   const std::vector<RunResult>& runs, const std::string& format);

/// Amplitudes of orders 1..5 of a signal sampled uniformly over an integer number of periods.
std::array<double, 5> order_amplitudes(const std::vector<double>& signal, int periods);

}  // namespace bevelsim::mbs
