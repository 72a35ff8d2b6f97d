// The torsional drivetrain model: see model.hpp and mbs.hpp for the equations.
#include "model.hpp"

#include <Eigen/QR>
#include <cmath>
#include <algorithm>
#include <deque>
#include <map>

#include "bevelsim/units.hpp"

namespace bevelsim::mbs {

namespace {
// Smooth sign for the brake: full torque beyond 1e-3 rad/s.
constexpr double kBrakeSpeed = 1e-3;
}  // namespace

Model::Model(const Scenario& s, const MeshPlugin& mesh, double driver_speed, double driver_angle0)
    : mesh_(mesh), driver_(s.driver), driver_angle0_(driver_angle0), pose_(s.mesh.pose) {
  nb_ = static_cast<int>(s.bodies.size());
  std::map<std::string, int> idx;
  J_.resize(nb_);
  for (int b = 0; b < nb_; ++b) {
    idx[s.bodies[static_cast<std::size_t>(b)].name] = b;
    J_[b] = s.bodies[static_cast<std::size_t>(b)].inertia;
  }
  auto at = [&](const std::string& n) { return idx.at(n); };
  pinion_ = at(s.mesh.pinion);
  gear_ = at(s.mesh.gear);
  if (s.driver.kind == Scenario::Driver::Kind::speed || s.driver.kind == Scenario::Driver::Kind::ramp) {
    prescribed_ = at(s.driver.body);
  } else {
    driven_ = at(s.driver.body);
    if (s.driver.kind == Scenario::Driver::Kind::motor) nz_ = 1;
  }
  driver_speed_ = driver_speed;

  int h = -1, L = -1, R = -1;
  if (s.differential) {
    h = at(s.differential->housing);
    L = at(s.differential->left);
    R = at(s.differential->right);
    J_[L] += s.differential->side_gear_inertia;
    J_[R] += s.differential->side_gear_inertia;
    if (prescribed_ == L || prescribed_ == R || prescribed_ == h)
      throw InputError(s.driver.where, "driver.body", s.driver.body,
                       "a prescribed speed on a body of the differential is not supported", "a body on the input side");
  }
  // generalised coordinates
  std::vector<int> col(static_cast<std::size_t>(nb_), -1);
  for (int b = 0; b < nb_; ++b)
    if (b != prescribed_ && b != L && b != R) col[static_cast<std::size_t>(b)] = ng_++;
  const int col_d = (h >= 0) ? ng_++ : -1;
  T_ = Eigen::MatrixXd::Zero(nb_, ng_);
  for (int b = 0; b < nb_; ++b)
    if (col[static_cast<std::size_t>(b)] >= 0) T_(b, col[static_cast<std::size_t>(b)]) = 1.0;
  if (h >= 0) {
    const int ch = col[static_cast<std::size_t>(h)];
    T_(L, ch) = 1.0;
    T_(L, col_d) = 1.0;
    T_(R, ch) = 1.0;
    T_(R, col_d) = -1.0;
  }
  const Eigen::MatrixXd M = T_.transpose() * J_.asDiagonal() * T_;
  Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) throw NumericalError("mbs: the mass matrix is not positive definite");
  Minv_ = llt.solve(Eigen::MatrixXd::Identity(ng_, ng_));
  MT_ = Minv_ * T_.transpose();
  for (int c = 0; c < ng_; ++c)
    for (int r = 0; r < nb_; ++r)
      if (T_(r, c) != 0.0) T_nz_.push_back({r, c, T_(r, c)});
  for (int c = 0; c < nb_; ++c)
    for (int r = 0; r < ng_; ++r)
      if (MT_(r, c) != 0.0) MT_nz_.push_back({r, c, MT_(r, c)});

  for (const auto& c : s.couplings) {
    Element e{at(c.from), at(c.to), c.stiffness, c.damping, 0.5 * c.backlash};
    if (e.half_play > 0) backlash_couplings_.push_back(static_cast<int>(couplings_.size()));
    couplings_.push_back(e);
  }
  for (const auto& l : s.loads) loads_.push_back({at(l.body), l.kind, l.torque, l.coefficient, l.exponent});
  const double masses[4] = {s.mesh.pinion_mass, s.mesh.pinion_mass, s.mesh.gear_mass, s.mesh.pinion_tilt_inertia};
  for (std::size_t k = 0; k < 4; ++k)
    if (s.mesh.supports[k].active) {
      pidx_[k] = np_++;
      pm_[k] = masses[k];
      pk_[k] = s.mesh.supports[k].stiffness;
      pc_[k] = s.mesh.supports[k].damping;
    }

  // rigid kinematics: body speeds per unit driver speed (breadth-first over the elements)
  const int root = prescribed_ >= 0 ? prescribed_ : driven_;
  kin_speed_ = Eigen::VectorXd::Constant(nb_, std::nan(""));
  kin_speed_[root] = 1.0;
  const double i = mesh_.ratio();
  for (bool changed = true; changed;) {
    changed = false;
    auto set = [&](int b, double v) {
      if (std::isnan(kin_speed_[b])) {
        kin_speed_[b] = v;
        changed = true;
      }
    };
    for (const Element& e : couplings_) {
      if (!std::isnan(kin_speed_[e.a])) set(e.b, kin_speed_[e.a]);
      if (!std::isnan(kin_speed_[e.b])) set(e.a, kin_speed_[e.b]);
    }
    if (!std::isnan(kin_speed_[pinion_])) set(gear_, kin_speed_[pinion_] / i);
    if (!std::isnan(kin_speed_[gear_])) set(pinion_, kin_speed_[gear_] * i);
    if (h >= 0) {
      if (!std::isnan(kin_speed_[h])) {
        set(L, kin_speed_[h]);
        set(R, kin_speed_[h]);
      }
      if (!std::isnan(kin_speed_[L])) set(h, kin_speed_[L]);
      if (!std::isnan(kin_speed_[R])) set(h, kin_speed_[R]);
    }
  }
  for (int b = 0; b < nb_; ++b)
    if (std::isnan(kin_speed_[b]))
      throw InputError(s.bodies[static_cast<std::size_t>(b)].where, "bodies.name", s.bodies[static_cast<std::size_t>(b)].name,
                       "not connected to the driven body through couplings, the mesh or the differential");
  pinion_speed_ = driver_speed_ * kin_speed_[pinion_];
  {
    Eigen::VectorXd k = kin_speed_;
    if (prescribed_ >= 0) k[prescribed_] = 0.0;  // carried by the prescribed angle itself
    G_ = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(T_).solve(k);
  }

  // bodies on the gear side of the mesh
  std::vector<bool> side(static_cast<std::size_t>(nb_), false);
  std::deque<int> todo{gear_};
  side[static_cast<std::size_t>(gear_)] = true;
  while (!todo.empty()) {
    const int b = todo.front();
    todo.pop_front();
    auto visit = [&](int o) {
      if (!side[static_cast<std::size_t>(o)]) {
        side[static_cast<std::size_t>(o)] = true;
        todo.push_back(o);
      }
    };
    for (const Element& e : couplings_) {
      if (e.a == b) visit(e.b);
      if (e.b == b) visit(e.a);
    }
    if (h >= 0 && (b == h || b == L || b == R)) {
      visit(h);
      visit(L);
      visit(R);
    }
  }
  if (side[static_cast<std::size_t>(pinion_)])
    throw InputError(s.mesh.where_diagram, "mesh", "", "the pinion is also connected to the gear other than through the mesh");
  for (int b = 0; b < nb_; ++b)
    if (side[static_cast<std::size_t>(b)]) gear_side_.push_back(b);
}

void Model::drive(double t, double& s, double& sd, double& sdd) const {
  s = sd = sdd = 0.0;
  if (prescribed_ < 0 || driver_.kind == Scenario::Driver::Kind::speed) {
    s = driver_angle0_ + driver_speed_ * t;
    sd = driver_speed_;
    return;
  }
  const double w0 = driver_.speed, w1 = driver_.end_speed, T = driver_.ramp_time;
  const double a = (w1 - w0) / T;
  if (t < T) {
    s = driver_angle0_ + w0 * t + 0.5 * a * t * t;
    sd = w0 + a * t;
    sdd = a;
  } else {
    s = driver_angle0_ + w0 * T + 0.5 * a * T * T + w1 * (t - T);
    sd = w1;
  }
}

double Model::motor_torque(double, double omega, double z, double* d_omega, double* d_z) const {
  double tq = driver_.gain_p * (driver_speed_ - omega) + driver_.gain_i * z;
  double dw = -driver_.gain_p, dz = driver_.gain_i;
  if (driver_.torque > 0 && std::abs(tq) > driver_.torque) {
    tq = std::copysign(driver_.torque, tq);
    dw = dz = 0.0;
  }
  if (d_omega) *d_omega = dw;
  if (d_z) *d_z = dz;
  return tq;
}

void Model::torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double z,
                    const std::array<double, 4>& pose, Eigen::VectorXd& tau,
                    Eigen::MatrixXd* Kq, Eigen::MatrixXd* Cq, Eigen::VectorXd* dz,
                    MeshPlugin::Torques* mesh_out) const {
  tau.setZero(nb_);
  if (Kq) Kq->setZero(nb_, nb_);
  if (Cq) Cq->setZero(nb_, nb_);
  if (dz) dz->setZero(nb_);
  for (const Element& e : couplings_) {
    const double d = q[e.a] - q[e.b], dd = qd[e.a] - qd[e.b];
    double defl = d, contact = 1.0;
    if (e.half_play > 0) {
      if (d > e.half_play) defl = d - e.half_play;
      else if (d < -e.half_play) defl = d + e.half_play;
      else { defl = 0.0; contact = 0.0; }
    }
    const double m = e.k * defl + contact * e.c * dd;
    tau[e.a] -= m;
    tau[e.b] += m;
    if (Kq) {
      const double k = contact * e.k;
      (*Kq)(e.a, e.a) -= k; (*Kq)(e.a, e.b) += k; (*Kq)(e.b, e.a) += k; (*Kq)(e.b, e.b) -= k;
    }
    if (Cq) {
      const double c = contact * e.c;
      (*Cq)(e.a, e.a) -= c; (*Cq)(e.a, e.b) += c; (*Cq)(e.b, e.a) += c; (*Cq)(e.b, e.b) -= c;
    }
  }
  const MeshPlugin::Torques mt = mesh_.evaluate(q[pinion_], q[gear_], qd[pinion_], qd[gear_], pose, Kq || Cq);
  tau[pinion_] += mt.pinion;
  tau[gear_] += mt.gear;
  if (Kq) {
    (*Kq)(pinion_, pinion_) += mt.d[0][0]; (*Kq)(pinion_, gear_) += mt.d[0][1];
    (*Kq)(gear_, pinion_) += mt.d[1][0];   (*Kq)(gear_, gear_) += mt.d[1][1];
  }
  if (Cq) {
    (*Cq)(pinion_, pinion_) += mt.d[0][2]; (*Cq)(pinion_, gear_) += mt.d[0][3];
    (*Cq)(gear_, pinion_) += mt.d[1][2];   (*Cq)(gear_, gear_) += mt.d[1][3];
  }
  if (mesh_out) *mesh_out = mt;
  for (const Load& l : loads_) {
    const double w = qd[l.body];
    switch (l.kind) {
      case Scenario::Load::Kind::torque: tau[l.body] -= l.torque; break;
      case Scenario::Load::Kind::brake: {
        const double th = std::tanh(w / kBrakeSpeed);
        tau[l.body] -= l.torque * th;
        if (Cq) (*Cq)(l.body, l.body) -= l.torque * (1.0 - th * th) / kBrakeSpeed;
        break;
      }
      case Scenario::Load::Kind::resistance: {
        const double aw = std::abs(w);
        tau[l.body] -= l.coefficient * std::pow(aw, l.exponent) * (w < 0 ? -1.0 : 1.0);
        if (Cq && aw > 0) (*Cq)(l.body, l.body) -= l.coefficient * l.exponent * std::pow(aw, l.exponent - 1.0);
        break;
      }
    }
  }
  if (driven_ >= 0) {
    if (driver_.kind == Scenario::Driver::Kind::torque) {
      tau[driven_] += driver_.torque;
    } else {
      double dw = 0, dzz = 0;
      tau[driven_] += motor_torque(t, qd[driven_], z, &dw, &dzz);
      if (Cq) (*Cq)(driven_, driven_) += dw;
      if (dz) (*dz)[driven_] += dzz;
    }
  }
}

void Model::bodies(double t, const double* y, Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
  double r, rd, rdd;
  drive(t, r, rd, rdd);
  // q = T (G r + u), q̇ = T (G ṙ + u̇)
  q.setZero(nb_);
  qd.setZero(nb_);
  const double* ud = y + ng_;
  for (const Entry& e : T_nz_) {
    q[e.row] += e.value * (G_[e.col] * r + y[e.col]);
    qd[e.row] += e.value * (G_[e.col] * rd + ud[e.col]);
  }
  if (prescribed_ >= 0) {
    q[prescribed_] = r;
    qd[prescribed_] = rd;
  }
}

std::array<double, 4> Model::pose_at(const double* y) const {
  std::array<double, 4> p = pose_;
  for (std::size_t k = 0; k < 4; ++k)
    if (pidx_[k] >= 0) p[k] += y[ip() + pidx_[k]];
  return p;
}

const Model::Cache& Model::at(double t, const double* y) const {
  Cache& c = cache_;
  const std::size_t N = static_cast<std::size_t>(n());
  if (c.valid && c.t == t && std::equal(y, y + N, c.y.begin())) return c;
  c.valid = false;
  c.y.assign(y, y + N);
  c.t = t;
  bodies(t, y, c.q, c.qd);
  const Eigen::VectorXd& q = c.q;
  const Eigen::VectorXd& qd = c.qd;
  const double z = nz_ ? y[2 * ng_] : 0.0;
  c.pose = pose_at(y);
  torques(t, q, qd, z, c.pose, c.tau, nullptr, nullptr, nullptr, &c.mesh);
  // energy rates: in, out, dissipated, mesh
  std::array<double, 4>& p = c.powers;
  p = {};
  for (std::size_t k = 0; k < 4; ++k)
    if (pidx_[k] >= 0) {
      const double v = y[ipd() + pidx_[k]];
      p[2] += pc_[k] * v * v;
      p[3] += c.mesh.pose_force[k] * v;
    }
  for (const Element& e : couplings_) {
    const double d = q[e.a] - q[e.b], dd = qd[e.a] - qd[e.b];
    if (e.half_play <= 0 || std::abs(d) > e.half_play) p[2] += e.c * dd * dd;
  }
  p[3] += c.mesh.pinion * qd[pinion_] + c.mesh.gear * qd[gear_];
  for (const Load& l : loads_) {
    const double w = qd[l.body];
    double tl = 0.0;
    if (l.kind == Scenario::Load::Kind::torque) tl = l.torque;
    else if (l.kind == Scenario::Load::Kind::brake) tl = l.torque * std::tanh(w / kBrakeSpeed);
    else tl = l.coefficient * std::pow(std::abs(w), l.exponent) * (w < 0 ? -1.0 : 1.0);
    p[1] += tl * w;
  }
  double r, rd, rdd;
  drive(t, r, rd, rdd);
  if (prescribed_ >= 0) {
    c.driver_torque = J_[prescribed_] * rdd - c.tau[prescribed_];  // the reaction of the prescribed motion
    p[0] = c.driver_torque * rd;
  } else {
    c.driver_torque = driver_.kind == Scenario::Driver::Kind::torque ? driver_.torque
                                                                      : motor_torque(t, qd[driven_], z, nullptr, nullptr);
    p[0] = c.driver_torque * qd[driven_];
  }
  c.valid = true;
  return c;
}

int Model::rhs(double t, const double* y, double* ydot) const {
  const Cache& c = at(t, y);
  Eigen::Map<Eigen::VectorXd> out(ydot, n());
  out.head(ng_) = Eigen::Map<const Eigen::VectorXd>(y + ng_, ng_);
  double r, rd, rdd;
  drive(t, r, rd, rdd);
  out.segment(ng_, ng_).setZero();
  for (const Entry& e : MT_nz_) out[ng_ + e.row] += e.value * c.tau[e.col];
  if (rdd != 0.0) out.segment(ng_, ng_) -= G_ * rdd;
  if (nz_) out[2 * ng_] = driver_speed_ - c.qd[driven_];
  for (std::size_t k = 0; k < 4; ++k)
    if (pidx_[k] >= 0) {
      const int i = pidx_[k];
      const double pk = y[ip() + i], pv = y[ipd() + i];
      out[ip() + i] = pv;
      out[ipd() + i] = (c.mesh.pose_force[k] - pk_[k] * pk - pc_[k] * pv) / pm_[k];
    }
  return c.mesh.status == 2 ? 1 : 0;  // BVS_DISCARD_OUT_OF_RANGE: CVODE retries with a smaller step
}

void Model::jacobian(double t, const double* y, double* Jout) const {
  Eigen::VectorXd q, qd, tau, dz;
  Eigen::MatrixXd Kq, Cq;
  bodies(t, y, q, qd);
  const double z = nz_ ? y[2 * ng_] : 0.0;
  MeshPlugin::Torques mt;
  torques(t, q, qd, z, pose_at(y), tau, &Kq, &Cq, &dz, &mt);
  const int N = n();
  Eigen::Map<Eigen::MatrixXd> J(Jout, N, N);
  J.setZero();
  J.block(0, ng_, ng_, ng_).setIdentity();
  J.block(ng_, 0, ng_, ng_) = MT_ * Kq * T_;
  J.block(ng_, ng_, ng_, ng_) = MT_ * Cq * T_;
  if (nz_) {
    J.block(ng_, 2 * ng_, ng_, 1) = MT_ * dz;
    J.block(2 * ng_, ng_, 1, ng_) = -T_.row(driven_);
  }
  for (std::size_t k = 0; k < 4; ++k) {
    if (pidx_[k] < 0) continue;
    const int i = pidx_[k], row = ipd() + i;
    // torsional rows: the mesh torques change with the pose
    J.block(ng_, ip() + i, ng_, 1) = MT_.col(pinion_) * mt.d[0][4 + k] + MT_.col(gear_) * mt.d[1][4 + k];
    J(ip() + i, ipd() + i) = 1.0;
    const auto& dQ = mt.d_pose_force[k];
    J.block(row, 0, 1, ng_) = (dQ[0] * T_.row(pinion_) + dQ[1] * T_.row(gear_)) / pm_[k];
    J.block(row, ng_, 1, ng_) = (dQ[2] * T_.row(pinion_) + dQ[3] * T_.row(gear_)) / pm_[k];
    for (std::size_t kk = 0; kk < 4; ++kk)
      if (pidx_[kk] >= 0) J(row, ip() + pidx_[kk]) = dQ[4 + kk] / pm_[k];
    J(row, ip() + i) -= pk_[k] / pm_[k];
    J(row, ipd() + i) = -pc_[k] / pm_[k];
  }
}

std::array<double, 4> Model::powers(double t, const double* y) const { return at(t, y).powers; }

void Model::roots(double t, const double* y, double* g) const {
  Eigen::VectorXd q, qd;
  bodies(t, y, q, qd);
  for (std::size_t k = 0; k < backlash_couplings_.size(); ++k) {
    const Element& e = couplings_[static_cast<std::size_t>(backlash_couplings_[k])];
    const double d = q[e.a] - q[e.b];
    g[2 * k] = d - e.half_play;
    g[2 * k + 1] = d + e.half_play;
  }
}

const Model::Outputs& Model::outputs(double t, const double* y) const { return at(t, y); }

double Model::energy(double t, const double* y) const {
  Eigen::VectorXd q, qd;
  bodies(t, y, q, qd);
  double e = 0.5 * (J_.array() * qd.array().square()).sum();
  for (const Element& c : couplings_) {
    const double d = q[c.a] - q[c.b];
    double defl = d;
    if (c.half_play > 0) defl = d > c.half_play ? d - c.half_play : d < -c.half_play ? d + c.half_play : 0.0;
    e += 0.5 * c.k * defl * defl;
  }
  for (std::size_t k = 0; k < 4; ++k)
    if (pidx_[k] >= 0) {
      const double p = y[ip() + pidx_[k]], v = y[ipd() + pidx_[k]];
      e += 0.5 * pm_[k] * v * v + 0.5 * pk_[k] * p * p;
    }
  return e;
}

std::string Model::last_mesh_state() const {
  if (!cache_.valid) return "no mesh evaluation yet";
  const MeshPlugin::Torques& m = cache_.mesh;
  static const char* contact[] = {"none (separated)", "drive flank", "coast flank"};
  return "last mesh evaluation at t = " + units::format_number(cache_.t) + " s: plugin status " + std::to_string(m.status) +
         ", contact " + (m.contact >= 0 && m.contact <= 2 ? contact[m.contact] : "?") + ", flags " +
         std::to_string(m.flags) + ", TEtotal " + units::format_number(m.te_total) + " rad, TEuL " +
         units::format_number(m.te_loaded) + " rad";
}

double Model::driver_angle(double t) const {
  double s, sd, sdd;
  drive(t, s, sd, sdd);
  return s;
}

double Model::pitch_of_driver() const {
  return 2.0 * 3.141592653589793238 / mesh_.teeth_pinion() / std::abs(kin_speed_[pinion_]);
}

std::vector<double> Model::kinematic_state() const {
  // angles: zero, the gear side turned back so that the mesh is in drive contact
  const std::array<double, 4> pose = pose_;
  const MeshPlugin::Torques free = mesh_.evaluate(0.0, 0.0, 0.0, 0.0, pose, false);
  const double shift = free.te_load_free + 0.25 * mesh_.te_loaded_max();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(nb_);
  for (int b : gear_side_) dq[b] = -shift;
  if (prescribed_ >= 0) dq[prescribed_] = 0.0;
  // the deviations from the rigid motion: zero speeds; the angles put the mesh into contact
  std::vector<double> y(static_cast<std::size_t>(n()), 0.0);
  Eigen::Map<Eigen::VectorXd>(y.data(), ng_) = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(T_).solve(dq);
  return y;
}

std::vector<double> Model::equilibrium() const {
  std::vector<double> y = kinematic_state();
  // unknowns: u (ng), the motor integral (nz), the pose deflections p (np)
  const int nx = ng_ + nz_ + np_;
  auto to_state = [&](const Eigen::VectorXd& x) {
    std::vector<double> yy = y;
    for (int k = 0; k < ng_; ++k) yy[static_cast<std::size_t>(k)] = x[k];
    if (nz_) yy[static_cast<std::size_t>(2 * ng_)] = x[ng_];
    for (int k = 0; k < np_; ++k) yy[static_cast<std::size_t>(ip() + k)] = x[ng_ + nz_ + k];
    return yy;
  };
  auto residual = [&](const Eigen::VectorXd& x, Eigen::MatrixXd* Jr) {
    const std::vector<double> yy = to_state(x);
    Eigen::VectorXd q, qd, tau, dz;
    Eigen::MatrixXd Kq, Cq;
    bodies(0.0, yy.data(), q, qd);
    MeshPlugin::Torques mt;
    torques(0.0, q, qd, nz_ ? x[ng_] : 0.0, pose_at(yy.data()), tau, Jr ? &Kq : nullptr, Jr ? &Cq : nullptr,
            Jr ? &dz : nullptr, &mt);
    Eigen::VectorXd r(ng_ + np_);
    r.head(ng_) = T_.transpose() * tau;
    if (Jr) {
      Jr->setZero(ng_ + np_, nx);
      Jr->block(0, 0, ng_, ng_) = T_.transpose() * Kq * T_;
      if (nz_) Jr->block(0, ng_, ng_, 1) = T_.transpose() * dz;
    }
    for (std::size_t k = 0; k < 4; ++k) {
      if (pidx_[k] < 0) continue;
      const int i = pidx_[k];
      r[ng_ + i] = mt.pose_force[k] - pk_[k] * yy[static_cast<std::size_t>(ip() + i)];
      if (Jr) {
        Jr->block(0, ng_ + nz_ + i, ng_, 1) = T_.row(pinion_).transpose() * mt.d[0][4 + k] + T_.row(gear_).transpose() * mt.d[1][4 + k];
        const auto& dQ = mt.d_pose_force[k];
        Jr->block(ng_ + i, 0, 1, ng_) = dQ[0] * T_.row(pinion_) + dQ[1] * T_.row(gear_);
        for (std::size_t kk = 0; kk < 4; ++kk)
          if (pidx_[kk] >= 0) (*Jr)(ng_ + i, ng_ + nz_ + pidx_[kk]) = dQ[4 + kk];
        (*Jr)(ng_ + i, ng_ + nz_ + i) -= pk_[k];
      }
    }
    return r;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx);
  for (int k = 0; k < ng_; ++k) x[k] = y[static_cast<std::size_t>(k)];
  double scale = 1.0;
  for (const Load& l : loads_) scale = std::max({scale, std::abs(l.torque), std::abs(l.coefficient)});
  const double tol = 1e-10 * scale;
  Eigen::MatrixXd Jr;
  Eigen::VectorXd r = residual(x, &Jr);
  for (int it = 0; it < 200 && r.lpNorm<Eigen::Infinity>() > tol; ++it) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Jr);
    cod.setThreshold(1e-12);
    const Eigen::VectorXd dx = cod.solve(-r);
    double lambda = 1.0;
    const double rn = r.norm();
    Eigen::VectorXd xn = x + dx, rr = residual(xn, nullptr);
    for (int ls = 0; ls < 40 && !(rr.norm() < rn); ++ls) {
      lambda *= 0.5;
      xn = x + lambda * dx;
      rr = residual(xn, nullptr);
    }
    if (!(rr.norm() < rn)) break;
    x = xn;
    r = residual(x, &Jr);
  }
  if (!(r.lpNorm<Eigen::Infinity>() <= tol))
    throw NumericalError("mbs: no static equilibrium found at t = 0 (residual " +
                         units::format_number(r.lpNorm<Eigen::Infinity>()) +
                         " N*m or N): the loads may not be balanced by the driver (e.g. unequal torques on an open "
                         "differential, or a torque driver), or the mesh is out of contact; "
                         "set [initial] static_equilibrium = false");
  return to_state(x);
}

}  // namespace bevelsim::mbs
