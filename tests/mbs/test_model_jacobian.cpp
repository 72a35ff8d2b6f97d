// The drivetrain model's analytic Jacobian ∂f/∂y against central finite differences of its
// right-hand side, on a model that exercises every block: a motor with a PI controller, couplings,
// an open differential with side-gear inertia, the mesh with pose-dependent diagrams, and elastic
// supports in V, H, G, α.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "../../src/mbs/model.hpp"
#include "bevelsim/diagram.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace bevelsim;

TEST(MbsModel, AnalyticJacobianMatchesFiniteDifferences) {
  const fs::path dir = bevelsim::test::scratch_dir("bevelsim-jac");
  diagram::SyntheticParams p;
  p.teeth_pinion = 11;
  p.teeth_gear = 41;
  p.stiffness = 5e8;
  p.stiffness_harmonics = {{0.1, 0.3}};
  p.te_harmonics = {{5e-6, 0.2}};
  p.te_per_pose = {0.02, -0.01, 0.015, 1e-3};
  p.damping = 2000;
  p.mesh_point_per_pose = {diagram::Vec3{0.1, 0.0, 0.2}, diagram::Vec3{0.0, 0.3, 0.0}, diagram::Vec3{0.0, 0.0, 0.5},
                           diagram::Vec3{0.0, 0.01, 0.0}};
  p.line_of_action_per_pose = {diagram::Vec3{0.5, 0.0, 0.0}, diagram::Vec3{0.0, 0.2, 0.0}, diagram::Vec3{0.0, 0.0, 0.3},
                               diagram::Vec3{0.1, 0.0, 0.0}};
  p.n_pose = {3, 3, 3, 3};
  p.pose_min = {-2e-4, -2e-4, -2e-4, -1e-3};
  p.pose_max = {2e-4, 2e-4, 2e-4, 1e-3};
  p.n_phi = 32;
  p.n_te = 12;
  p.rate_max = 20.0;
  const fs::path d = dir / "jac.h5";
  diagram::write(diagram::SyntheticModel(p).tabulate("jacobian test"), d);
  const fs::path f = dir / "jac.toml";
  std::ofstream(f) << "format_version = \"1.0\"\nkind = \"scenario\"\nduration = \"1 s\"\n"
                      "[[bodies]]\nname = \"motor\"\ninertia = \"0.01 kg*m^2\"\n"
                      "[[bodies]]\nname = \"pinion\"\ninertia = \"0.002 kg*m^2\"\n"
                      "[[bodies]]\nname = \"housing\"\ninertia = \"0.05 kg*m^2\"\n"
                      "[[bodies]]\nname = \"left\"\ninertia = \"0.003 kg*m^2\"\n"
                      "[[bodies]]\nname = \"right\"\ninertia = \"0.004 kg*m^2\"\n"
                      "[[bodies]]\nname = \"wheel\"\ninertia = \"1.0 kg*m^2\"\n"
                      "[[couplings]]\nfrom = \"motor\"\nto = \"pinion\"\nstiffness = \"3e4 N*m/rad\"\ndamping = \"2 N*m*s/rad\"\n"
                      "[[couplings]]\nfrom = \"left\"\nto = \"wheel\"\nstiffness = \"6e3 N*m/rad\"\ndamping = \"3 N*m*s/rad\"\n"
                      "[mesh]\npinion = \"pinion\"\ngear = \"housing\"\ndiagram = \"" + d.string() + "\"\n"
                      "V = \"0.01 mm\"\n"
                      "[mesh.supports]\npinion_mass = \"2 kg\"\ngear_mass = \"6 kg\"\npinion_tilt_inertia = \"0.004 kg*m^2\"\n"
                      "V = { stiffness = \"2e8 N/m\", damping = \"50 N*s/m\" }\nH = { stiffness = \"3e8 N/m\" }\n"
                      "G = { stiffness = \"4e8 N/m\", damping = \"10 N*s/m\" }\nalpha = { stiffness = \"2e6 N*m/rad\" }\n"
                      "[differential]\nhousing = \"housing\"\nleft = \"left\"\nright = \"right\"\nside_gear_inertia = \"0.001 kg*m^2\"\n"
                      "[driver]\nbody = \"motor\"\ntype = \"motor\"\nspeed = \"2000 rpm\"\ngain_p = \"50 N*m*s/rad\"\ngain_i = \"2000 N*m/rad\"\n"
                      "[[loads]]\nbody = \"wheel\"\ntype = \"resistance\"\ncoefficient = 0.05\n"
                      "[[loads]]\nbody = \"right\"\ntype = \"torque\"\ntorque = \"100 N*m\"\n";
  const Scenario sc = load_scenario(f);
  const mbs::MeshPlugin mesh(sc.mesh, BEVELSIM_MESH_PLUGIN);
  const mbs::Model model(sc, mesh, sc.driver.speed);
  const int n = model.n();
  ASSERT_EQ(model.npose(), 4);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> y = model.kinematic_state();
    // a random state near the operating point: small deflections and rates
    for (int k = 0; k < model.ng(); ++k) y[static_cast<std::size_t>(k)] += 2e-5 * U(rng);
    for (int k = model.ng(); k < n; ++k) y[static_cast<std::size_t>(k)] += (k < 2 * model.ng() ? 0.2 : 2e-5) * U(rng);
    const double t = 1e-3 * trial;
    std::vector<double> J(static_cast<std::size_t>(n * n));
    model.jacobian(t, y.data(), J.data());
    std::vector<double> fp(static_cast<std::size_t>(n)), fm(static_cast<std::size_t>(n));
    double worst = 0;
    for (int j = 0; j < n; ++j) {
      const double h = 1e-7 * std::max(1e-4, std::abs(y[static_cast<std::size_t>(j)]));
      std::vector<double> yp = y, ym = y;
      yp[static_cast<std::size_t>(j)] += h;
      ym[static_cast<std::size_t>(j)] -= h;
      model.rhs(t, yp.data(), fp.data());
      model.rhs(t, ym.data(), fm.data());
      for (int i = 0; i < n; ++i) {
        const double fd = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / (2 * h);
        const double an = J[static_cast<std::size_t>(i + j * n)];
        double scale = 0;
        for (int jj = 0; jj < n; ++jj) scale = std::max(scale, std::abs(J[static_cast<std::size_t>(i + jj * n)]));
        const double err = std::abs(fd - an) / std::max(scale, 1e-12);
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-5) << "trial " << trial << " ∂f" << i << "/∂y" << j << ": analytic " << an << ", FD " << fd;
      }
    }
    RecordProperty("worst_relative_error_" + std::to_string(trial), std::to_string(worst));
  }
}
