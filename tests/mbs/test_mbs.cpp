// mbs_host's simulator against closed forms (REFERENCES.md, "Gear-pair dynamics"), each computed
// here from the parameters of an analytic synthetic mesh (exact data: diagram::SyntheticModel):
//  - two inertias on a linear mesh: ω_n² = k (rP²/JP + rG²/JG);
//  - harmonic TE excitation: the loaded TE follows r²·|H(r)|, |H| = 1/sqrt((1−r²)² + (2ζr)²);
//  - quasi-static limit: TE = TE_qs(φ), solving F(φ, TE) = F_applied;
//  - overcritical limit: TE → TE*, ⟨F(φ, TE*)⟩ = F_applied, ripple ∝ 1/Ω²;
//  - energy balance over a run; clearance nonlinearity (Kahraman & Singh 1990): hysteresis.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "bevelsim/diagram.hpp"
#include "bevelsim/mbs.hpp"
#include "cli.hpp"

namespace fs = std::filesystem;
using namespace bevelsim;
constexpr double pi = std::numbers::pi;

namespace {

const fs::path kPlugin = BEVELSIM_MESH_PLUGIN;

fs::path scratch() {
  return bevelsim::test::scratch_dir("bevelsim-mbs");
}

// A linear synthetic mesh with consistent kinematics: Σ = 90°, the mesh point on the gear radius
// rG and the pinion radius rG/i, the line of action tangential; then the torsional stiffness on
// the gear is kθ = c0·rG² and the pinion torque is −τG/i exactly.
struct MeshSpec {
  int z1 = 10, z2 = 41;
  double c0 = 4e8, rG = 0.1;
  double eps = 0.0;      // stiffness harmonic
  double A = 0.0;        // TELf harmonic amplitude, rad
  double damping = 0.0;  // N·s/m
  double backlash = 0.0; // m at rG (coast flank when > 0)
  double te_per_V = 0.0;  // ∂TELf/∂V, rad/m
  int nphi = 96;
  double i() const { return static_cast<double>(z2) / z1; }
  double ktheta() const { return c0 * rG * rG; }
};

fs::path make_diagram(const MeshSpec& m, const std::string& name) {
  diagram::SyntheticParams p;
  p.teeth_pinion = m.z1;
  p.teeth_gear = m.z2;
  p.stiffness = m.c0;
  if (m.eps != 0) p.stiffness_harmonics = {{m.eps, 0.0}};
  if (m.A != 0) p.te_harmonics = {{m.A, 0.0}};
  p.damping = m.damping;
  p.coast = m.backlash > 0;
  p.backlash = m.backlash;
  p.mesh_point = {0.0, m.rG, m.rG / m.i()};
  p.line_of_action = {1.0, 0.0, 0.0};
  p.sliding_direction = {0.0, 0.0, 1.0};
  p.gear_radius = m.rG;
  p.te_per_pose = {m.te_per_V, 0.0, 0.0, 0.0};
  if (m.te_per_V != 0) {  // a V axis, so that the slope is tabulated
    p.n_pose = {3, 1, 1, 1};
    p.pose_min = {-2e-4, 0, 0, 0};
    p.pose_max = {2e-4, 0, 0, 0};
  }
  p.n_phi = m.nphi;
  p.n_te = 8;
  p.n_rate = 3;
  p.rate_max = 10.0;
  const fs::path f = scratch() / (name + ".h5");
  diagram::write(diagram::SyntheticModel(p).tabulate("test_mbs"), f);
  return f;
}

// Two bodies, pinion (prescribed speed, or driven by a torque) and gear (load torque).
Scenario scenario(const std::string& body, const std::string& name) {
  const fs::path f = scratch() / (name + ".toml");
  std::ofstream(f) << "format_version = \"1.0\"\nkind = \"scenario\"\n" << body;
  return load_scenario(f);
}

std::string two_bodies(double JP, double JG, const fs::path& diagram, const std::string& driver, double TL,
                       const std::string& extra = "") {
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "duration = \"1 s\"\n"
                "[[bodies]]\nname = \"pinion\"\ninertia = \"%.17g kg*m^2\"\n"
                "[[bodies]]\nname = \"gear\"\ninertia = \"%.17g kg*m^2\"\n"
                "[mesh]\npinion = \"pinion\"\ngear = \"gear\"\ndiagram = \"%s\"\n"
                "[driver]\nbody = \"pinion\"\n%s\n"
                "[[loads]]\nbody = \"gear\"\ntype = \"torque\"\ntorque = \"%.17g N*m\"\n"
                "[solver]\nrtol = 1e-8\natol = 1e-12\n%s",
                JP, JG, diagram.string().c_str(), driver.c_str(), TL, extra.c_str());
  return buf;
}

std::vector<double> tail(const std::vector<double>& v, std::size_t n) { return {v.end() - static_cast<long>(n), v.end()}; }

}  // namespace

TEST(Mbs, TwoInertiaNaturalFrequency) {
  MeshSpec m;
  const fs::path d = make_diagram(m, "linear");
  const double JP = 0.002, JG = 0.05, k = m.ktheta(), i = m.i();
  const double wn = std::sqrt(k * (1.0 / (i * i * JP) + 1.0 / JG));  // rP = rG/i
  const double te_max = 1e-4 / m.rG;                                  // the synthetic's TE axis
  const double TL = k * 0.5 * te_max;                                  // mean TEuL = te_max/2
  const double wp = 0.1 * wn / m.z1;                                   // mesh frequency f_n/10
  const Scenario sc = scenario(two_bodies(JP, JG, d,
                                          "type = \"torque\"\ntorque = \"" + std::to_string(TL / i) +
                                              " N*m\"\nspeed = \"" + std::to_string(wp) + " rad/s\"",
                                          TL, "[initial]\nstatic_equilibrium = false\n[output]\nsamples_per_mesh_period = 2048.0\n"),
                               "two_inertia");
  mbs::Simulator sim(sc, kPlugin);
  mbs::SimulationOptions o;
  o.settle_periods = 0;
  o.keep_periods = 3;  // 30 vibration periods
  const mbs::RunResult r = sim.run(o);
  // zero crossings of TEuL − mean, linearly interpolated
  const double mean = TL / k;
  std::vector<double> up;
  for (std::size_t j = 1; j < r.time.size(); ++j) {
    const double a = r.te_loaded[j - 1] - mean, b = r.te_loaded[j] - mean;
    if (a < 0 && b >= 0) up.push_back(r.time[j - 1] + (r.time[j] - r.time[j - 1]) * a / (a - b));
  }
  ASSERT_GE(up.size(), 10u);
  const double period = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  EXPECT_NEAR(2 * pi / period / wn, 1.0, 0.005) << "measured " << 2 * pi / period << " rad/s, ω_n " << wn;
  // the oscillation is about the static deflection TL/kθ with the start amplitude te_max/4
  EXPECT_NEAR(*std::max_element(r.te_loaded.begin(), r.te_loaded.end()), 0.75 * te_max, 0.01 * te_max);
}

TEST(Mbs, HarmonicTransmissionErrorResponse) {
  for (const double ratio : {0.5, 1.0, 2.0}) {
    SCOPED_TRACE(ratio);
    MeshSpec m;
    m.A = 2e-6;
    const double JG = 0.05, zeta = 0.1, k = m.ktheta();
    const double wn = std::sqrt(k / JG);
    m.damping = 2 * zeta * std::sqrt(k * JG) / (m.rG * m.rG);  // cθ = d·rG²
    const fs::path d = make_diagram(m, "harmonic");
    const double wp = ratio * wn / m.z1;  // mesh frequency = r·ω_n
    const Scenario sc = scenario(two_bodies(0.002, JG, d, "type = \"speed\"\nspeed = \"" + std::to_string(wp) + " rad/s\"",
                                            k * 20 * m.A, "[output]\nsamples_per_mesh_period = 64.0\n"),
                                 "harmonic");
    mbs::Simulator sim(sc, kPlugin);
    mbs::SimulationOptions o;
    o.settle_periods = std::ceil(12.0 * ratio / (2 * pi * zeta)) * 3;
    o.keep_periods = 20;
    const mbs::RunResult r = sim.run(o);
    const auto amp = mbs::order_amplitudes(tail(r.te_loaded, 20 * 64), 20)[0];
    const double H = 1.0 / std::sqrt(std::pow(1 - ratio * ratio, 2) + std::pow(2 * zeta * ratio, 2));
    EXPECT_NEAR(amp / (m.A * ratio * ratio * H), 1.0, 0.02) << "TEuL amplitude " << amp;
  }
}

TEST(Mbs, QuasiStaticLimit) {
  MeshSpec m;
  m.eps = 0.2;
  m.A = 2e-6;
  const double JG = 0.05, zeta = 0.05, k0 = m.ktheta();
  m.damping = 2 * zeta * std::sqrt(k0 * JG) / (m.rG * m.rG);
  const fs::path d = make_diagram(m, "qs");
  const double wn = std::sqrt(k0 / JG), wp = 0.01 * wn / m.z1, TL = 30.0 * k0 * m.A;
  const Scenario sc = scenario(two_bodies(0.002, JG, d, "type = \"speed\"\nspeed = \"" + std::to_string(wp) + " rad/s\"", TL,
                                          "[output]\nsamples_per_mesh_period = 128.0\n"),
                               "qs");
  mbs::Simulator sim(sc, kPlugin);
  mbs::SimulationOptions o;
  o.settle_periods = 1;
  o.keep_periods = 2;
  const mbs::RunResult r = sim.run(o);
  double err = 0, lo = 1e300, hi = -1e300;
  for (std::size_t j = 128; j < r.time.size(); ++j) {
    const double phi = wp * r.time[j];
    const double qs = m.A * std::cos(m.z1 * phi) + TL / (k0 * (1 + m.eps * std::cos(m.z1 * phi)));
    err = std::max(err, std::abs(r.te_total[j] - qs));
    lo = std::min(lo, qs);
    hi = std::max(hi, qs);
  }
  EXPECT_LT(err, 0.01 * (hi - lo)) << "max |TE − TE_qs| " << err << " of p-p " << hi - lo;
}

TEST(Mbs, OvercriticalLimit) {
  // parametric excitation only (no TELf: with damping on dTEuL/dt a TELf ripple is transmitted ∝ ζ/r)
  MeshSpec m;
  m.eps = 0.2;
  const double JG = 0.05, zeta = 0.1, k0 = m.ktheta();
  m.damping = 2 * zeta * std::sqrt(k0 * JG) / (m.rG * m.rG);
  const fs::path d = make_diagram(m, "oc");
  const double wn = std::sqrt(k0 / JG), TL = 60e-6 * k0;
  // ⟨k0 (1 + ε cos) TE*⟩ = TL  →  TE* = TL/k0; the mean of TE_qs = TL/k(φ) is TL⟨1/k⟩ = TE*/sqrt(1 − ε²)
  const double te_star = TL / k0, te_qs_mean = te_star / std::sqrt(1 - m.eps * m.eps);
  std::array<double, 2> ripple{};
  const std::array<double, 2> ratios = {8.0, 16.0};
  for (std::size_t c = 0; c < 2; ++c) {
    const double wp = ratios[c] * wn / m.z1;
    const Scenario sc = scenario(two_bodies(0.002, JG, d, "type = \"speed\"\nspeed = \"" + std::to_string(wp) + " rad/s\"",
                                            TL, "[output]\nsamples_per_mesh_period = 64.0\n"),
                                 "oc");
    mbs::Simulator sim(sc, kPlugin);
    mbs::SimulationOptions o;
    o.settle_periods = std::ceil(9.0 * ratios[c] / (2 * pi * zeta)) + 20;
    o.keep_periods = 10;
    const mbs::RunResult r = sim.run(o);
    EXPECT_NEAR(r.te_mean / te_star, 1.0, 2e-3) << "r = " << ratios[c];
    EXPECT_GT(std::abs(r.te_mean - te_qs_mean), 0.01 * te_star) << "TE* is not the mean of TE_qs";
    ripple[c] = r.te_peak_to_peak;
  }
  EXPECT_NEAR(ripple[0] / ripple[1], 4.0, 0.4) << "ripple ∝ 1/Ω²: " << ripple[0] << " vs " << ripple[1];
}

class MbsSolver : public ::testing::TestWithParam<const char*> {};

TEST_P(MbsSolver, EnergyBalance) {
  MeshSpec m;  // conservative: constant stiffness, no TELf, no mesh damping
  const fs::path d = make_diagram(m, "energy");
  const std::string body =
      "duration = \"0.05 s\"\n"
      "[[bodies]]\nname = \"motor\"\ninertia = \"0.01 kg*m^2\"\n"
      "[[bodies]]\nname = \"pinion\"\ninertia = \"0.002 kg*m^2\"\n"
      "[[bodies]]\nname = \"gear\"\ninertia = \"0.05 kg*m^2\"\n"
      "[[bodies]]\nname = \"wheel\"\ninertia = \"0.5 kg*m^2\"\n"
      "[[couplings]]\nfrom = \"motor\"\nto = \"pinion\"\nstiffness = \"3e4 N*m/rad\"\ndamping = \"2 N*m*s/rad\"\n"
      "[[couplings]]\nfrom = \"gear\"\nto = \"wheel\"\nstiffness = \"1e5 N*m/rad\"\ndamping = \"5 N*m*s/rad\"\n"
      "[mesh]\npinion = \"pinion\"\ngear = \"gear\"\ndiagram = \"" + d.string() + "\"\n"
      "[driver]\nbody = \"motor\"\ntype = \"speed\"\nspeed = \"1500 rpm\"\n"
      "[[loads]]\nbody = \"wheel\"\ntype = \"resistance\"\ncoefficient = 0.02\nexponent = 2.0\n"
      "[initial]\nstatic_equilibrium = false\n"
      "[solver]\nrtol = 1e-9\natol = 1e-13\nlinear_solver = \"" + std::string(GetParam()) + "\"\n";
  const Scenario sc = scenario(body, std::string("energy_") + GetParam());
  mbs::Simulator sim(sc, kPlugin);
  const mbs::RunResult r = sim.run({});
  auto mesh_pe = [&](double teul) { return teul > 0 ? 0.5 * m.ktheta() * teul * teul : 0.0; };
  const double dE = (r.energy_end + mesh_pe(r.te_loaded.back())) - (r.energy_start + mesh_pe(r.te_loaded.front()));
  const double balance = r.work_in - r.work_out - r.dissipated - dE;
  ASSERT_GT(r.work_in, 0.0);
  EXPECT_GT(r.dissipated, 1e-3 * r.work_in) << "the test must exercise the damping";
  EXPECT_LT(std::abs(balance), 1e-5 * r.work_in)
      << "in " << r.work_in << " out " << r.work_out << " diss " << r.dissipated << " ΔE " << dE;
  // and the mesh did no net work beyond its elastic energy (conservative)
  EXPECT_LT(std::abs(r.mesh_work + mesh_pe(r.te_loaded.back()) - mesh_pe(r.te_loaded.front())), 1e-5 * r.work_in);
  // dense LU and KLU solve the same problem: the same work to the tolerance
  static double dense_work = 0;
  if (std::string(GetParam()) == "dense") {
    dense_work = r.work_in;
  } else if (dense_work > 0) {
    EXPECT_NEAR(r.work_in / dense_work, 1.0, 1e-6);
  }
}
INSTANTIATE_TEST_SUITE_P(LinearSolvers, MbsSolver, ::testing::Values("dense", "klu"));

TEST(Mbs, BacklashJumpHysteresis) {
  MeshSpec m;
  m.A = 4e-6;
  m.backlash = 1e-5;  // 100 µrad at rG = 0.1 m
  const double JG = 0.05, zeta = 0.04, k = m.ktheta();
  m.damping = 2 * zeta * std::sqrt(k * JG) / (m.rG * m.rG);
  const fs::path d = make_diagram(m, "backlash");
  const double wn = std::sqrt(k / JG), TL = k * 2.5 * m.A;
  auto sweep = [&](const char* dir) {
    char extra[512];
    std::snprintf(extra, sizeof extra,
                  "[sweep]\npinion_speed = { min = \"%.17g rad/s\", max = \"%.17g rad/s\", points = 15 }\n"
                  "direction = \"%s\"\nsettle_mesh_periods = 150\nkeep_mesh_periods = 40\n"
                  "[output]\nsamples_per_mesh_period = 32.0\n",
                  0.6 * wn / m.z1, 1.3 * wn / m.z1, dir);
    std::string body = two_bodies(0.002, JG, d, "type = \"speed\"\nspeed = \"100 rpm\"", TL, extra);
    body.replace(body.find("duration = \"1 s\"\n"), 17, "");
    const Scenario sc = scenario(body, std::string("sweep_") + dir);
    mbs::Simulator sim(sc, kPlugin);
    const std::vector<double> speeds = sc.sweep->schedule();
    std::vector<std::pair<double, double>> amp;  // (r, TE amplitude)
    for (std::size_t j = 0; j < speeds.size(); ++j) {
      mbs::SimulationOptions o;
      o.pinion_speed = speeds[j];
      if (j > 0) {
        o.start_from = true;
        o.initial_state = sim.final_state();
      }
      const mbs::RunResult r = sim.run(o);
      amp.emplace_back(speeds[j] * m.z1 / wn, 0.5 * r.te_peak_to_peak);
    }
    std::sort(amp.begin(), amp.end());
    return amp;
  };
  const auto up = sweep("up"), down = sweep("down");
  ASSERT_EQ(up.size(), down.size());
  // largest jump of each sweep, in its own direction
  auto jump_at = [](const std::vector<std::pair<double, double>>& a) {
    std::size_t best = 1;
    for (std::size_t j = 1; j < a.size(); ++j)
      if (std::abs(a[j].second - a[j - 1].second) > std::abs(a[best].second - a[best - 1].second)) best = j;
    return 0.5 * (a[best].first + a[best - 1].first);
  };
  double hysteresis = 0;
  for (std::size_t j = 0; j < up.size(); ++j)
    std::printf("  r = %.3f  TE amplitude up %.3f µrad, down %.3f µrad\n", up[j].first, up[j].second * 1e6,
                down[j].second * 1e6);
  for (std::size_t j = 0; j < up.size(); ++j) hysteresis = std::max(hysteresis, std::abs(up[j].second - down[j].second));
  const double peak = std::max_element(up.begin(), up.end(), [](auto& a, auto& b) { return a.second < b.second; })->second;
  EXPECT_GT(hysteresis, 0.3 * peak) << "up and down sweeps must differ near the resonance";
  EXPECT_GT(jump_at(up), jump_at(down)) << "softening: the up-sweep jumps up at a higher frequency than the down-sweep jumps down";
}

// Elastic supports (pose V, H, G, α). The synthetic line of action is tangential (along x), so the
// mesh pushes the pinion along the common perpendicular only: Q_V = F_P·x = −F_G,x, and H, G, α
// carry no load. Static: V = Q_V / k_V (+ the TE follows ∂TELf/∂V); dynamic: the pinion on its V
// support rings at sqrt(k_V / m_P) when the forces do not depend on the pose.
namespace {
const char* kSupports =
    "[mesh.supports]\npinion_mass = \"2 kg\"\ngear_mass = \"6 kg\"\npinion_tilt_inertia = \"0.004 kg*m^2\"\n"
    "V = { stiffness = \"2e8 N/m\", damping = \"0 N*s/m\" }\n"
    "H = { stiffness = \"3e8 N/m\", damping = \"100 N*s/m\" }\n"
    "G = { stiffness = \"4e8 N/m\", damping = \"100 N*s/m\" }\n"
    "alpha = { stiffness = \"2e6 N*m/rad\", damping = \"1 N*m*s/rad\" }\n";

// The two-body drivetrain on elastic supports, the pinion at `rpm`, the gear loaded to TEuL = 200 µrad.
Scenario supported(const MeshSpec& m, const std::string& name, const char* rpm, const char* spp) {
  const fs::path d = make_diagram(m, name);
  std::string body = two_bodies(0.002, 0.05, d, std::string("type = \"speed\"\nspeed = \"") + rpm + " rpm\"",
                                m.ktheta() * 200e-6, std::string("[output]\nsamples_per_mesh_period = ") + spp + "\n");
  body.insert(body.find("[driver]"), kSupports);
  return scenario(body, name);
}
mbs::SimulationOptions one_period() {
  mbs::SimulationOptions o;
  o.settle_periods = 0;
  o.keep_periods = 1;
  return o;
}
}

TEST(Mbs, SupportsStaticDeflection) {
  MeshSpec m;
  m.te_per_V = 0.05;  // rad/m: 10 µrad of TELf per 0.2 mm of V
  const double k = m.ktheta(), TL = k * 200e-6, kV = 2e8;
  const Scenario sc = supported(m, "supports_static", "30", "16.0");
  mbs::Simulator sim(sc, kPlugin);
  const mbs::RunResult r = sim.run(one_period());
  const auto& pose = r.pose_history.front();
  const double Fx = r.mesh_wrench.front()[0];  // force on the gear along x
  EXPECT_NEAR(std::abs(Fx), TL / m.rG, 1e-6 * TL / m.rG);
  EXPECT_NEAR(pose[0], -Fx / kV, 1e-6 * std::abs(Fx / kV));
  EXPECT_NEAR(pose[1], 0.0, 1e-12);
  EXPECT_NEAR(pose[2], 0.0, 1e-12);
  EXPECT_NEAR(pose[3], 0.0, 1e-12);
  // the load-free TE follows the support deflection through ∂TELf/∂V
  EXPECT_NEAR(r.te_load_free.front(), m.te_per_V * pose[0], 1e-9 * std::abs(m.te_per_V * pose[0]) + 1e-15);
  EXPECT_NEAR(r.te_total.front(), m.te_per_V * pose[0] + TL / k, 1e-6 * TL / k);
}

TEST(Mbs, SupportsNaturalFrequencyAndEnergy) {
  MeshSpec m;
  const double k = m.ktheta(), kV = 2e8, mP = 2.0;
  const Scenario sc = supported(m, "supports_dyn", "120", "2048.0");
  mbs::Simulator sim(sc, kPlugin);
  const mbs::SimulationOptions o = one_period();
  const mbs::RunResult eq = sim.run(o);
  const double V_eq = eq.pose_history.back()[0];
  // displace the pinion along V by 5 µm from its equilibrium and let it ring
  mbs::SimulationOptions o2 = o;
  o2.start_from = true;
  o2.initial_state = sim.final_state();
  const std::size_t iV = 2 * sim.degrees_of_freedom();  // state: u, u̇, then the pose deflections (V first)
  o2.initial_state[iV] += 5e-6;
  o2.keep_periods = 1;
  const mbs::RunResult r = sim.run(o2);
  std::vector<double> up;
  for (std::size_t j = 1; j < r.time.size(); ++j) {
    const double a = r.pose_history[j - 1][0] - V_eq, b = r.pose_history[j][0] - V_eq;
    if (a < 0 && b >= 0) up.push_back(r.time[j - 1] + (r.time[j] - r.time[j - 1]) * a / (a - b));
  }
  ASSERT_GE(up.size(), 10u);
  const double w = 2 * pi * static_cast<double>(up.size() - 1) / (up.back() - up.front());
  EXPECT_NEAR(w / std::sqrt(kV / mP), 1.0, 0.005);
  // energy: the books balance with the supports' kinetic, elastic and dissipated energy and the
  // mesh's work in the pose directions
  auto mesh_pe = [&](double teul) { return teul > 0 ? 0.5 * k * teul * teul : 0.0; };
  const double dE = r.energy_end + mesh_pe(r.te_loaded.back()) - r.energy_start - mesh_pe(r.te_loaded.front());
  const double pose_work = r.mesh_work + mesh_pe(r.te_loaded.back()) - mesh_pe(r.te_loaded.front());  // beyond the torsional
  const double balance = r.work_in - r.work_out - r.dissipated + pose_work - dE;
  EXPECT_LT(std::abs(balance), 1e-6 * (std::abs(r.work_out) + 0.5 * kV * 25e-12))
      << "ΔE " << dE << " in " << r.work_in << " out " << r.work_out << " diss " << r.dissipated << " mesh " << r.mesh_work
      << " E0 " << r.energy_start << " E1 " << r.energy_end;
}
