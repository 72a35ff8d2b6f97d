// The torsional drivetrain model (private to the mbs stage): generalised coordinates, the
// right-hand side, its analytic Jacobian, energy rates and event functions. No SUNDIALS here.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "bevelsim/mbs.hpp"

namespace bevelsim::mbs {

class Model {
 public:
  /// driver_speed: of the driver body, rad/s; driver_angle0: the driver's reference angle at t = 0.
  ///
  /// The state holds the deviations u from the rigid kinematic motion g_ref(t) = G·r(t) (r the
  /// driver's reference angle: the prescribed angle, or ω_ref·t for a torque or motor driver), so
  /// that the tolerances act on deflections of micro-radians rather than on angles that grow
  /// without bound:  g = G r(t) + u,  M ü = Tᵀ τ − M G r̈(t).
  Model(const Scenario& s, const MeshPlugin& mesh, double driver_speed, double driver_angle0 = 0.0);

  int ng() const noexcept { return ng_; }           ///< generalised coordinates
  /// State size: u, u̇ (ng each), the motor integral (nz), the pose deflections p, ṗ (np each).
  int n() const noexcept { return 2 * ng_ + nz_ + 2 * np_; }
  int npose() const noexcept { return np_; }
  /// Whether state i is a rate (u̇ or ṗ) rather than a deflection or the motor integral.
  bool is_rate(int i) const noexcept { return (i >= ng_ && i < 2 * ng_) || i >= ipd(); }
  /// The pose (V, H, G, α) at a state: the mounting pose plus the support deflections.
  std::array<double, 4> pose_at(const double* y) const;
  int nroots() const noexcept { return static_cast<int>(backlash_couplings_.size()) * 2; }
  int nbodies() const noexcept { return nb_; }

  /// ẏ = f(t, y). Returns > 0 when the plugin asked to discard the step.
  int rhs(double t, const double* y, double* ydot) const;
  /// J = ∂f/∂y, column-major n × n.
  void jacobian(double t, const double* y, double* J) const;
  /// Energy rates: input power, output power, dissipated power, power of the mesh on the bodies.
  std::array<double, 4> powers(double t, const double* y) const;
  /// Event functions: each backlash coupling's deflection at ±b/2.
  void roots(double t, const double* y, double* g) const;

  /// Body angles and speeds at a state.
  void bodies(double t, const double* y, Eigen::VectorXd& q, Eigen::VectorXd& qd) const;
  struct Outputs {
    MeshPlugin::Torques mesh;
    double driver_torque = 0.0;
    std::array<double, 4> pose{};
    Eigen::VectorXd q, qd;  ///< body angles and speeds
  };
  /// The outputs at (t, y); the reference is valid until the model is next evaluated at another point.
  const Outputs& outputs(double t, const double* y) const;
  /// Kinetic energy of all bodies and elastic energy of the couplings (not of the mesh).
  double energy(double t, const double* y) const;

  /// The static equilibrium at t = 0 with all bodies at their kinematic speeds (quasi-static:
  /// accelerations zero), by Newton's method with minimum-norm steps, so that neutral modes (an
  /// open differential with equal loads) stay where they are. Throws NumericalError.
  std::vector<double> equilibrium() const;
  /// A state with kinematic speeds and the mesh just in drive contact (start of a run).
  std::vector<double> kinematic_state() const;

  /// The last mesh evaluation (status, contact, flags, TE), for solver diagnostics.
  std::string last_mesh_state() const;
  double pinion_speed() const noexcept { return pinion_speed_; }
  bool prescribed() const noexcept { return prescribed_ >= 0; }
  /// The driver's reference angle at time t (continue a sweep from it, less whole pitches).
  double driver_angle(double t) const;
  /// Driver angle of one pinion pitch.
  double pitch_of_driver() const;
  std::array<double, 4> pose() const noexcept { return pose_; }

 private:
  struct Element {
    int a = -1, b = -1;
    double k = 0, c = 0, half_play = 0;
  };
  struct Load {
    int body;
    Scenario::Load::Kind kind;
    double torque, coefficient, exponent;
  };
  // prescribed driver motion
  void drive(double t, double& s, double& sd, double& sdd) const;  // reference angle r(t) and rates
  /// Body torques τ (without the prescribed driver's reaction) and optionally Kq = ∂τ/∂q,
  /// Cq = ∂τ/∂q̇, dz = ∂τ/∂z.
  void torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double z,
               const std::array<double, 4>& pose, Eigen::VectorXd& tau,
               Eigen::MatrixXd* Kq, Eigen::MatrixXd* Cq, Eigen::VectorXd* dz, MeshPlugin::Torques* mesh_out) const;
  double motor_torque(double t, double omega, double z, double* d_omega, double* d_z) const;
  /// Everything at one (t, y), computed once: the integrator asks for the right-hand side and the
  /// energy rates at the same point, and the sampler asks for outputs there too. Not thread-safe: a
  /// Model belongs to one run.
  struct Cache : Outputs {
    double t = 0.0;
    bool valid = false;
    std::vector<double> y;
    Eigen::VectorXd tau;
    std::array<double, 4> powers{};
  };
  const Cache& at(double t, const double* y) const;
  mutable Cache cache_;
  Eigen::MatrixXd MT_;    // M⁻¹ Tᵀ
  // The nonzero entries of T and M⁻¹ Tᵀ (row, column, value), for the products of every right-hand
  // side: a few entries of mostly 0 and 1, where Eigen's general matrix-vector kernel cost more than
  // the arithmetic (bench_mbs).
  struct Entry {
    int row, col;
    double value;
  };
  std::vector<Entry> T_nz_, MT_nz_;

  const MeshPlugin& mesh_;
  int nb_ = 0, ng_ = 0, nz_ = 0;
  Eigen::VectorXd J_;     // body inertias
  Eigen::MatrixXd T_;     // q = T g + s(t) e_d
  Eigen::MatrixXd Minv_;  // (Tᵀ J T)⁻¹
  int prescribed_ = -1;   // body index of a speed/ramp driver
  // elastic supports in the pose directions
  int np_ = 0;
  std::array<int, 4> pidx_{-1, -1, -1, -1};  // index among the pose deflections, -1: rigid
  std::array<double, 4> pm_{}, pk_{}, pc_{};  // mass (inertia), stiffness, damping per direction
  int ip() const { return 2 * ng_ + nz_; }     // offset of p in the state
  int ipd() const { return 2 * ng_ + nz_ + np_; }
  int driven_ = -1;       // body of a motor or torque driver
  Scenario::Driver driver_;
  double driver_speed_ = 0.0, driver_angle0_ = 0.0;
  double pinion_speed_ = 0.0;
  std::vector<Element> couplings_;
  std::vector<int> backlash_couplings_;
  std::vector<Load> loads_;
  int pinion_ = -1, gear_ = -1;
  std::array<double, 4> pose_{};
  Eigen::VectorXd kin_speed_;  // body speeds per unit driver speed (rigid kinematics)
  Eigen::VectorXd G_;          // generalised coordinates of the rigid motion per unit driver angle
  std::vector<int> gear_side_; // bodies on the gear side of the mesh
};

}  // namespace bevelsim::mbs
