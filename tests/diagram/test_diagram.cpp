// SPDX-License-Identifier: MIT
// The diagram stage: file round trip and validation messages, and the interpolation, checked
// against functions it must reproduce exactly (multilinear: multilinear functions; cubic Hermite
// with three-point slopes: quadratics) and against its documented out-of-range policies.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>

#include "bevelsim/diagram.hpp"
#include "scratch.hpp"

namespace dg = bevelsim::diagram;
namespace fs = std::filesystem;

// the interpolation's kernels are compiled for baseline x86-64 and for AVX2 + FMA; a grid picks
// the second where the processor has it. The tests run both where it does.
namespace bevelsim::diagram {
struct GridTestAccess {
  static bool simd(const Grid& g) { return g.simd_; }
  static void set_simd(Grid& g, bool on) {
    g.simd_ = on;
    g.choose_kernels();
  }
};
}  // namespace bevelsim::diagram
using dg::GridTestAccess;

namespace {

fs::path temp(const std::string& name) {
  return bevelsim::test::scratch_dir("bevelsim_diagram_test") / name;
}

dg::Table table2(const std::vector<double>& x, const std::vector<double>& y, double (*f)(double, double)) {
  dg::Table t;
  t.axes = {{"x", "", x}, {"y", "", y}};
  t.components = {"f"};
  t.units = {""};
  for (double a : x)
    for (double b : y) t.values.push_back(f(a, b));
  return t;
}

TEST(DiagramFile, RoundTripKeepsEverything) {
  dg::SyntheticParams p;
  p.coast = true;
  p.te_harmonics = {{2e-5, 0.3}};
  p.n_pose = {2, 1, 3, 1};
  p.pose_min = {-1e-4, 0, -2e-4, 0};
  p.pose_max = {1e-4, 0, 2e-4, 0};
  const dg::DiagramSet a = dg::SyntheticModel(p).tabulate("provenance text");
  const fs::path f = temp("roundtrip.h5");
  dg::write(a, f);
  EXPECT_FALSE(fs::exists(f.string() + ".tmp-" + std::to_string(::getpid())));
  const dg::DiagramSet b = dg::read(f);
  EXPECT_EQ(b.header.teeth_pinion, a.header.teeth_pinion);
  EXPECT_EQ(b.header.ratio, a.header.ratio);
  EXPECT_EQ(b.header.provenance, "provenance text");
  EXPECT_EQ(b.header.gear_rotation_axis, a.header.gear_rotation_axis);
  ASSERT_TRUE(b.coast && b.drive.damping);
  EXPECT_EQ(b.drive.spring.values, a.drive.spring.values);
  EXPECT_EQ(b.coast->te_load_free.values, a.coast->te_load_free.values);
  EXPECT_EQ(b.drive.damping->axes[2].nodes, a.drive.damping->axes[2].nodes);
  EXPECT_EQ(b.drive.spring.axes[1].unit, "rad");
  fs::remove(f);
}

TEST(DiagramFile, WriterRefusesInvalidSetsNamingTheDataset) {
  dg::DiagramSet s = dg::SyntheticModel(dg::SyntheticParams{}).tabulate();
  auto message = [&](const dg::DiagramSet& x) {
    try {
      dg::write(x, temp("never.h5"));
    } catch (const dg::Error& e) {
      EXPECT_FALSE(fs::exists(temp("never.h5")));
      return std::string(e.what());
    }
    return std::string("no error");
  };
  dg::DiagramSet t = s;
  t.drive.spring.axes[1].nodes[2] = t.drive.spring.axes[1].nodes[1];
  EXPECT_NE(message(t).find("/drive/spring/te: axis not strictly increasing at index 2"), std::string::npos) << message(t);
  t = s;
  t.drive.te_load_free.values[5] = INFINITY;
  EXPECT_NE(message(t).find("/drive/te_load_free/values: non-finite value inf at [5,0,0,0,0]"), std::string::npos) << message(t);
  t = s;
  t.drive.spring.values.pop_back();
  EXPECT_NE(message(t).find("/drive/spring/values: has"), std::string::npos);
  t = s;
  t.header.ratio = 4.0;
  EXPECT_NE(message(t).find("/@ratio"), std::string::npos);
  t = s;
  t.drive.te_load_free.axes[0].nodes.back() = 1.0;  // spans more than a pitch
  EXPECT_NE(message(t).find("/drive/te_load_free/phi: phi axis spans"), std::string::npos) << message(t);
}

TEST(DiagramFile, ReaderErrorKinds) {
  try {
    dg::read(temp("absent.h5"));
    FAIL();
  } catch (const dg::Error& e) {
    EXPECT_EQ(e.kind(), dg::ErrorKind::open);
    EXPECT_NE(std::string(e.what()).find("absent.h5: no such file"), std::string::npos);
  }
}

// multilinear reproduces a bilinear function exactly, anywhere inside (non-uniform axes)
TEST(Grid, MultilinearIsExactForBilinearFunctions) {
  const dg::Table t = table2({0, 0.5, 2, 3}, {-1, 0, 4}, [](double x, double y) { return 1 + 2 * x - 3 * y + 0.5 * x * y; });
  const dg::Policy pol[2] = {dg::Policy::clamp, dg::Policy::clamp};
  const dg::Grid g(t, pol, 0, dg::Order::linear);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(0, 3), uy(-1, 4);
  for (int k = 0; k < 200; ++k) {
    const double x[2] = {ux(rng), uy(rng)};
    double v, grad[2];
    EXPECT_EQ(g.eval(x, &v, grad), 0u);
    EXPECT_NEAR(v, 1 + 2 * x[0] - 3 * x[1] + 0.5 * x[0] * x[1], 1e-13);
    EXPECT_NEAR(grad[0], 2 + 0.5 * x[1], 1e-12);
    EXPECT_NEAR(grad[1], -3 + 0.5 * x[0], 1e-12);
  }
}

// cubic Hermite with three-point slopes reproduces quadratics in the interior cells (non-uniform)
TEST(Grid, CubicIsExactForQuadraticsAndC1) {
  auto f = [](double x, double y) { return 1 + x * x - 2 * x * y + 0.3 * y * y; };
  const dg::Table t = table2({0, 0.4, 1.0, 1.5, 2.2, 3}, {0, 1, 1.5, 3, 4}, +[](double x, double y) { return 1 + x * x - 2 * x * y + 0.3 * y * y; });
  const dg::Policy pol[2] = {dg::Policy::clamp, dg::Policy::clamp};
  const dg::Grid g(t, pol, 0, dg::Order::cubic);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ux(0.4, 2.2), uy(1, 3);  // cells whose slopes are three-point
  for (int k = 0; k < 200; ++k) {
    const double x[2] = {ux(rng), uy(rng)};
    double v, grad[2];
    g.eval(x, &v, grad);
    EXPECT_NEAR(v, f(x[0], x[1]), 1e-12);
    EXPECT_NEAR(grad[0], 2 * x[0] - 2 * x[1], 1e-11);
  }
  // C1 across a node: one-sided difference quotients agree
  for (double node : {1.0, 1.5}) {
    const double e = 1e-7;
    double a, b, c, x0[2] = {node - e, 2.0}, x1[2] = {node, 2.0}, x2[2] = {node + e, 2.0};
    g.eval(x0, &a), g.eval(x1, &b), g.eval(x2, &c);
    EXPECT_NEAR((b - a) / e, (c - b) / e, 1e-5);
  }
}

// the first Hessian row (the plugin's ∂rate/∂φ and ∂rate/∂pose come from it)
TEST(Grid, HessianRowOfTheFirstAxis) {
  const dg::Policy pol[2] = {dg::Policy::clamp, dg::Policy::clamp};
  const dg::Table bil = table2({0, 0.5, 2, 3}, {-1, 0, 4}, [](double x, double y) { return 1 + 2 * x - 3 * y + 0.5 * x * y; });
  const dg::Grid gl(bil, pol, 0, dg::Order::linear);
  // quadratic in x times linear in y lies in the tensor-product cubic space: exact
  const dg::Table q = table2({0, 0.4, 1.0, 1.5, 2.2, 3}, {0, 1, 1.5, 3, 4},
                             [](double x, double y) { return 1 + x * x - 2 * x * y + x * x * y; });
  const dg::Grid gc(q, pol, 0, dg::Order::cubic);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(0.45, 2.1), uy(1.05, 2.9);
  for (int k = 0; k < 100; ++k) {
    const double x[2] = {ux(rng), uy(rng)};
    double v, g[2], h[2];
    gl.eval(x, &v, g, h);
    EXPECT_NEAR(h[0], 0.0, 1e-12);
    EXPECT_NEAR(h[1], 0.5, 1e-12);
    gc.eval(x, &v, g, h);
    EXPECT_NEAR(v, 1 + x[0] * x[0] - 2 * x[0] * x[1] + x[0] * x[0] * x[1], 1e-11);
    EXPECT_NEAR(h[0], 2 + 2 * x[1], 1e-9);
    EXPECT_NEAR(h[1], -2 + 2 * x[0], 1e-9);
  }
}

TEST(Grid, PeriodicWrapsAndConvergesOnATrigonometricFunction) {
  const double P = 2 * std::numbers::pi / 7;
  for (dg::Order order : {dg::Order::linear, dg::Order::cubic}) {
    double err[2];
    int r = 0;
    for (int n : {16, 32}) {
      dg::Table t;
      std::vector<double> x;
      for (int i = 0; i < n; ++i) x.push_back(P * i / n);
      t.axes = {{"phi", "rad", x}};
      t.components = {"f"};
      t.units = {""};
      for (double a : x) t.values.push_back(std::cos(7 * a + 0.2));
      const dg::Policy pol[1] = {dg::Policy::periodic};
      const dg::Grid g(t, pol, P, order);
      double worst = 0;
      for (int k = 0; k < 500; ++k) {
        const double a = -3 * P + 7 * P * k / 500.0;
        double v;
        EXPECT_EQ(g.eval(&a, &v), 0u);
        worst = std::max(worst, std::abs(v - std::cos(7 * a + 0.2)));
      }
      // multilinear: the error bound h²/8 max|f''|
      if (order == dg::Order::linear) {
        EXPECT_LE(worst, std::pow(P / n, 2) / 8 * 49 * (1 + 1e-9));
      }
      err[r++] = worst;
    }
    // convergence order: 2 for linear, at least 3 for cubic
    EXPECT_GT(std::log2(err[0] / err[1]), order == dg::Order::linear ? 1.9 : 2.9);
  }
}

// what the plugin does: one location per input shared by the grids over it, and the value with its
// φ derivative alone; both must give eval()'s numbers exactly
TEST(Grid, SharedSupportsAndTheFirstAxisDerivativeMatchEval) {
  const dg::Table a = table2({0, 0.5, 2, 3}, {-1, 0, 4}, [](double x, double y) { return std::sin(x) * (1 + y * y); });
  const dg::Table b = table2({0, 0.5, 2, 3}, {-1, 0, 4}, [](double x, double y) { return std::cos(x + y); });
  const dg::Table c = table2({0, 0.5, 2, 3.5}, {-1, 0, 4}, [](double x, double y) { return x * y; });
  const dg::Policy pol[2] = {dg::Policy::clamp, dg::Policy::extrapolate};
  for (dg::Order order : {dg::Order::linear, dg::Order::cubic}) {
    const dg::Grid ga(a, pol, 0, order), gb(b, pol, 0, order), gc(c, pol, 0, order);
    EXPECT_TRUE(ga.same_axis(0, gb, 0));
    EXPECT_TRUE(ga.same_axis(1, gb, 1));
    EXPECT_FALSE(ga.same_axis(0, gc, 0));  // other nodes
    EXPECT_FALSE(ga.same_axis(0, ga, 1));  // other policy and nodes
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> ux(-0.5, 3.5), uy(-1, 5);
    for (int k = 0; k < 100; ++k) {
      const double x[2] = {ux(rng), uy(rng)};
      dg::Grid::Support s[2];
      for (int j = 0; j < 2; ++j) ga.locate(j, x[j], s[j], 2);
      const dg::Grid::Support* p[2] = {&s[0], &s[1]};
      for (const dg::Grid* g : {&ga, &gb}) {
        double v, grad[2], h[2], v2, grad2[2], h2[2], v3, d0;
        const unsigned o = g->eval(x, &v, grad, h);
        EXPECT_EQ(g->eval_at(p, &v2, grad2, h2), o);
        EXPECT_EQ(g->eval_at_d0(p, &v3, &d0), o);
        EXPECT_EQ(v2, v);
        EXPECT_EQ(grad2[0], grad[0]);
        EXPECT_EQ(grad2[1], grad[1]);
        EXPECT_EQ(h2[1], h[1]);
        EXPECT_NEAR(v3, v, 1e-15 * (1 + std::abs(v)));
        EXPECT_NEAR(d0, grad[0], 1e-14 * (1 + std::abs(grad[0])));
      }
      // value weights only: the same value
      dg::Grid::Support s0[2];
      for (int j = 0; j < 2; ++j) ga.locate(j, x[j], s0[j], 0);
      const dg::Grid::Support* p0[2] = {&s0[0], &s0[1]};
      double v, v0;
      ga.eval(x, &v);
      ga.eval_at(p0, &v0);
      EXPECT_EQ(v0, v);
    }
  }
}

// A table over any number of axes: values f(x)[c] at the nodes, the component fastest.
dg::Table table_n(const std::vector<std::vector<double>>& nodes, int ncomp,
                  const std::function<double(const std::vector<double>&, int)>& f) {
  dg::Table t;
  for (std::size_t k = 0; k < nodes.size(); ++k) t.axes.push_back({"x" + std::to_string(k), "", nodes[k]});
  for (int c = 0; c < ncomp; ++c) t.components.push_back("f" + std::to_string(c)), t.units.push_back("");
  std::vector<std::size_t> i(nodes.size(), 0);
  std::vector<double> x(nodes.size());
  for (bool more = true; more;) {
    for (std::size_t k = 0; k < nodes.size(); ++k) x[k] = nodes[k][i[k]];
    for (int c = 0; c < ncomp; ++c) t.values.push_back(f(x, c));
    more = false;
    for (std::size_t k = nodes.size(); k-- > 0;) {  // odometer, last axis fastest
      if (++i[k] < nodes[k].size()) {
        more = true;
        break;
      }
      i[k] = 0;
    }
  }
  return t;
}

// The grids to check: as built (AVX2 + FMA where the processor has it) and, on such a processor,
// the same with the baseline kernels.
std::vector<dg::Grid> both_kernels(const dg::Grid& g) {
  std::vector<dg::Grid> v{g};
  if (GridTestAccess::simd(g)) {
    v.push_back(g);
    GridTestAccess::set_simd(v.back(), false);
  }
  return v;
}

// multilinear interpolation reproduces a function multilinear in every variable exactly: the
// blend (values, and their φ derivative as the plugin asks for it), the gradient's fold and the
// Hessian row, over six axes (the spring diagram's), six components, non-uniform nodes, and with
// single-node axes among them (not summed over)
TEST(Grid, MultilinearKernelsAreExactForMultilinearFunctions) {
  auto f = [](const std::vector<double>& x, int c) {
    double p = 1.0 + 0.1 * c;
    for (std::size_t k = 0; k < x.size(); ++k) p *= 1.0 + (0.3 + 0.05 * static_cast<double>(k + c)) * x[k];
    return p + 2.0 * x[0] - c * x[x.size() - 1];
  };
  auto df = [](const std::vector<double>& x, int c, std::size_t j) {  // ∂f/∂x_j
    double p = 1.0 + 0.1 * c;
    for (std::size_t k = 0; k < x.size(); ++k)
      p *= k == j ? 0.3 + 0.05 * static_cast<double>(k + c) : 1.0 + (0.3 + 0.05 * static_cast<double>(k + c)) * x[k];
    return p + (j == 0 ? 2.0 : 0.0) - (j == x.size() - 1 ? c : 0.0);
  };
  auto d2f = [](const std::vector<double>& x, int c, std::size_t j) {  // ∂²f/∂x_0∂x_j
    if (j == 0) return 0.0;
    double p = 1.0 + 0.1 * c;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double a = 0.3 + 0.05 * static_cast<double>(k + c);
      p *= k == 0 || k == j ? a : 1.0 + a * x[k];
    }
    return p;
  };
  const std::vector<double> ax = {-1, -0.2, 0.5, 1.5}, bx = {0, 0.3, 1}, one = {0.25};
  for (const auto& nodes : {std::vector<std::vector<double>>{ax, bx, ax, bx, bx, ax},
                            std::vector<std::vector<double>>{ax, one, bx, one, ax, bx, one},
                            std::vector<std::vector<double>>{one, ax, bx}}) {
    for (int nc : {1, 6}) {
      const dg::Table t = table_n(nodes, nc, f);
      const std::vector<dg::Policy> pol(nodes.size(), dg::Policy::clamp);
      for (const dg::Grid& g : both_kernels(dg::Grid(t, pol, 0, dg::Order::linear))) {
        std::mt19937 rng(5);
        const int D = static_cast<int>(nodes.size());
        for (int n = 0; n < 50; ++n) {
          std::vector<double> x(nodes.size());
          for (int k = 0; k < D; ++k)
            x[static_cast<std::size_t>(k)] = std::uniform_real_distribution<double>(
                nodes[static_cast<std::size_t>(k)].front(), nodes[static_cast<std::size_t>(k)].back())(rng);
          for (int k = 0; k < D; ++k)
            if (nodes[static_cast<std::size_t>(k)].size() == 1) x[static_cast<std::size_t>(k)] = 0.25;
          double v[6], v1[6], v2[6], d0[6], grad[6 * 8], hess[6 * 8];
          g.eval(x.data(), v);
          g.eval(x.data(), v1, grad, hess);
          dg::Grid::Support s[8];
          const dg::Grid::Support* p[8];
          for (int k = 0; k < D; ++k) g.locate(k, x[static_cast<std::size_t>(k)], s[k], 1), p[k] = &s[k];
          g.eval_at_d0(p, v2, d0);
          for (int c = 0; c < nc; ++c) {
            const double ref = f(x, c);
            EXPECT_NEAR(v[c], ref, 1e-13 * (1 + std::abs(ref)));
            EXPECT_NEAR(v1[c], ref, 1e-13 * (1 + std::abs(ref)));
            EXPECT_NEAR(v2[c], ref, 1e-13 * (1 + std::abs(ref)));
            const double r0 = nodes[0].size() > 1 ? df(x, c, 0) : 0.0;
            EXPECT_NEAR(d0[c], r0, 1e-12 * (1 + std::abs(r0)));
            for (int k = 0; k < D; ++k) {
              const std::size_t j = static_cast<std::size_t>(k);
              const double rg = nodes[j].size() > 1 ? df(x, c, j) : 0.0;
              const double rh = nodes[0].size() > 1 && nodes[j].size() > 1 ? d2f(x, c, j) : 0.0;
              EXPECT_NEAR(grad[c * D + k], rg, 1e-12 * (1 + std::abs(rg))) << "axis " << k;
              EXPECT_NEAR(hess[c * D + k], rh, 1e-12 * (1 + std::abs(rh))) << "axis " << k;
            }
          }
        }
      }
    }
  }
}

// eight axes (the most a grid takes), all varied: the blend and the fold at their largest
TEST(Grid, EightAxesMultilinear) {
  auto f = [](const std::vector<double>& x, int) {
    double p = 1;
    for (std::size_t k = 0; k < x.size(); ++k) p *= 1 + 0.1 * static_cast<double>(k + 1) * x[k];
    return p;
  };
  const std::vector<std::vector<double>> nodes(8, std::vector<double>{0, 0.4, 1});
  const dg::Table t = table_n(nodes, 1, f);
  const std::vector<dg::Policy> pol(8, dg::Policy::clamp);
  for (const dg::Grid& g : both_kernels(dg::Grid(t, pol, 0, dg::Order::linear))) {
    const std::vector<double> x = {0.1, 0.5, 0.9, 0.2, 0.7, 0.33, 0.05, 0.8};
    double v, v1, grad[8];
    g.eval(x.data(), &v);
    g.eval(x.data(), &v1, grad);
    EXPECT_NEAR(v, f(x, 0), 1e-14);
    EXPECT_NEAR(v1, f(x, 0), 1e-14);
    const double h = 1e-6;  // f is linear in each x_k: the central difference is exact but for rounding
    for (std::size_t k = 0; k < 8; ++k) {
      std::vector<double> xp = x, xm = x;
      xp[k] += h, xm[k] -= h;
      EXPECT_NEAR(grad[k], (f(xp, 0) - f(xm, 0)) / (2 * h), 1e-9);
    }
  }
}

// a periodic last axis: its last cell joins the last node to the first one a period on, so that
// its two nodes are not neighbours in memory (the blend's other kernel)
TEST(Grid, MultilinearAcrossThePeriodicWrapOfTheLastAxis) {
  const double P = 1.0;
  const std::vector<double> x = {0, 1, 2}, y = {0, 0.25, 0.5, 0.75};  // y periodic, P = 1
  auto f = [](double a, double b) { return std::sin(1 + a) * std::cos(2 * std::numbers::pi * b) + a; };
  for (int nc : {1, 6}) {
    const dg::Table t = table_n({x, y}, nc, [&](const std::vector<double>& p, int c) { return (c + 1) * f(p[0], p[1]); });
    const dg::Policy pol[2] = {dg::Policy::clamp, dg::Policy::periodic};
    for (const dg::Grid& g : both_kernels(dg::Grid(t, pol, P, dg::Order::linear))) {
      const double a = 1.3, b = 0.9 + 3 * P;  // cell x 1..2, cell y 0.75..1 (the wrap), three periods on
      const double tx = 0.3, ty = (0.9 - 0.75) / 0.25;
      const double ref = (1 - tx) * ((1 - ty) * f(1, 0.75) + ty * f(1, 0)) + tx * ((1 - ty) * f(2, 0.75) + ty * f(2, 0));
      const double p[2] = {a, b};
      double v[6], grad[12];
      g.eval(p, v);
      for (int c = 0; c < nc; ++c) EXPECT_NEAR(v[c], (c + 1) * ref, 1e-14 * (c + 1));
      g.eval(p, v, grad);  // the fold: the same value
      for (int c = 0; c < nc; ++c) EXPECT_NEAR(v[c], (c + 1) * ref, 1e-14 * (c + 1));
    }
  }
}

// cubic over five axes (the TELf diagram's) and six (the spring's, six components): exact for
// products of quadratics in the interior cells; the values without a gradient equal those with one
// to the bit (a host that asks for the Jacobian on some calls only sees one function)
TEST(Grid, CubicKernelsAreExactForProductsOfQuadratics) {
  auto q = [](double x, std::size_t k, int c) { return 1 + 0.2 * static_cast<double>(k + c) * x - 0.1 * x * x; };
  auto dq = [](double x, std::size_t k, int c) { return 0.2 * static_cast<double>(k + c) - 0.2 * x; };
  auto f = [&](const std::vector<double>& x, int c) {
    double p = 1;
    for (std::size_t k = 0; k < x.size(); ++k) p *= q(x[k], k, c);
    return p;
  };
  const std::vector<double> ax = {0, 0.5, 1.2, 1.6, 2.5, 3}, bx = {-1, 0, 0.7, 1.5, 2};
  for (const auto& nodes : {std::vector<std::vector<double>>{ax, bx, ax, bx, ax},
                            std::vector<std::vector<double>>{bx, ax, bx, ax, bx, ax}}) {
    for (int nc : {1, 6}) {
      const dg::Table t = table_n(nodes, nc, f);
      const std::vector<dg::Policy> pol(nodes.size(), dg::Policy::clamp);
      for (const dg::Grid& g : both_kernels(dg::Grid(t, pol, 0, dg::Order::cubic))) {
        std::mt19937 rng(6);
        const std::size_t D = nodes.size();
        for (int n = 0; n < 20; ++n) {
          std::vector<double> x(D);
          for (std::size_t k = 0; k < D; ++k)  // interior cells: three-point slopes at both ends
            x[k] = std::uniform_real_distribution<double>(nodes[k][1], nodes[k][nodes[k].size() - 2])(rng);
          double v[6], v1[6], v2[6], d0[6], grad[6 * 6], hess[6 * 6];
          g.eval(x.data(), v);
          g.eval(x.data(), v1, grad, hess);
          dg::Grid::Support s[6];
          const dg::Grid::Support* p[6];
          for (std::size_t k = 0; k < D; ++k) g.locate(static_cast<int>(k), x[k], s[k], 1), p[k] = &s[k];
          g.eval_at_d0(p, v2, d0);
          for (int c = 0; c < nc; ++c) {
            const double ref = f(x, c);
            EXPECT_NEAR(v[c], ref, 1e-12 * (1 + std::abs(ref)));
            EXPECT_EQ(v1[c], v[c]);
            EXPECT_EQ(v2[c], v[c]);
            for (std::size_t k = 0; k < D; ++k) {
              const double rg = f(x, c) / q(x[k], k, c) * dq(x[k], k, c);
              EXPECT_NEAR(grad[static_cast<std::size_t>(c) * D + k], rg, 1e-11 * (1 + std::abs(rg)));
            }
            EXPECT_EQ(d0[c], grad[static_cast<std::size_t>(c) * D]);
          }
        }
      }
    }
  }
}

// the two kernels of a processor with AVX2 agree on an arbitrary table (to rounding: the fused
// multiply-add rounds once), multilinear and cubic, values and gradients
TEST(Grid, BaselineAndAvx2KernelsAgree) {
  const std::vector<double> a = {0, 0.1, 0.25, 0.4, 0.6}, b = {-1, 0, 1, 2};
  std::mt19937 gen(8);
  std::uniform_real_distribution<double> u(-1, 1);
  const dg::Table t = table_n({a, b, a, b, a, b}, 6, [&](const std::vector<double>&, int) { return u(gen); });
  const std::vector<dg::Policy> pol = {dg::Policy::periodic, dg::Policy::extrapolate, dg::Policy::clamp,
                                       dg::Policy::clamp,    dg::Policy::clamp,       dg::Policy::clamp};
  for (dg::Order order : {dg::Order::linear, dg::Order::cubic}) {
    const std::vector<dg::Grid> g = both_kernels(dg::Grid(t, pol, 0.8, order));
    if (g.size() < 2) GTEST_SKIP() << "this processor runs the baseline kernels only";
    std::mt19937 rng(9);
    for (int n = 0; n < 100; ++n) {
      const double x[6] = {u(rng), 2 * u(rng), 0.3 + 0.4 * u(rng), 1 + 2 * u(rng), 0.3 + 0.3 * u(rng), 0.5 + u(rng)};
      double v[2][6], w[2][6], grad[2][36], hess[2][36];
      for (int i = 0; i < 2; ++i) g[i].eval(x, v[i]), g[i].eval(x, w[i], grad[i], hess[i]);
      for (int c = 0; c < 6; ++c) {
        EXPECT_NEAR(v[0][c], v[1][c], 1e-14);
        EXPECT_NEAR(w[0][c], w[1][c], 1e-14);
      }
      for (int i = 0; i < 36; ++i) {
        EXPECT_NEAR(grad[0][i], grad[1][i], 1e-12 * (1 + std::abs(grad[1][i])));
        EXPECT_NEAR(hess[0][i], hess[1][i], 1e-11 * (1 + std::abs(hess[1][i])));
      }
    }
  }
}

TEST(Grid, OutOfRangePolicies) {
  const dg::Table t = table2({0, 1, 2}, {0, 1}, [](double x, double y) { return x * x + y; });
  const dg::Policy pol[2] = {dg::Policy::extrapolate, dg::Policy::clamp};
  for (dg::Order order : {dg::Order::linear, dg::Order::cubic}) {
    const dg::Grid g(t, pol, 0, order);
    double v, grad[2];
    const double above[2] = {3, 0.5};  // extrapolated with the last secant slope (4 − 1) / 1
    EXPECT_EQ(g.eval(above, &v, grad), 1u);
    EXPECT_NEAR(v, 4 + 0.5 + 3 * 1, 1e-12);
    EXPECT_NEAR(grad[0], 3, 1e-12);
    const double clamped[2] = {1, 5};  // y clamped to 1, zero slope
    EXPECT_EQ(g.eval(clamped, &v, grad), 2u);
    EXPECT_NEAR(v, 1 + 1, 1e-12);
    EXPECT_EQ(grad[1], 0.0);
  }
}

// the synthetic model: zero force below contact, force along the line of action, moment = r × F
TEST(Synthetic, ClosedForm) {
  dg::SyntheticParams p;
  p.stiffness_harmonics = {{0.2, 0.0}};
  const dg::SyntheticModel m(p);
  const std::array<double, 4> q{};
  EXPECT_EQ(m.spring(false, 0.1, -1e-6, q)[0], 0.0);
  const auto w = m.spring(false, 0.0, 1e-4, q);
  const double fn = 4e8 * 1.2 * m.gear_radius() * 1e-4;
  const double n = std::hypot(0.9, 0.3, 0.3);
  EXPECT_NEAR(w[0], fn * 0.9 / n, 1e-9 * fn);
  EXPECT_NEAR(w[5], 0.0 * w[1] - 0.08 * w[0], 1e-9 * fn);  // Mz = mx Fy − my Fx
  // the coast flank's force turns the gear the other way
  const auto c = m.spring(true, 0.0, 1e-4, q);
  EXPECT_LT(c[5] * w[5], 0);
}

TEST(Synthetic, DampingRampMakesTheDampingForceContinuousAtFirstContact) {
  // F_D = d min(1, s/s_d) r_G rate along n (docs/diagram-format.md): zero at first contact, linear in the
  // approach s = r_G te below s_d, the full viscous law above; without a ramp it jumps to the full law.
  dg::SyntheticParams p;
  p.damping = 2000.0;
  p.damping_ramp = 5e-6;
  const dg::SyntheticModel m(p);
  const std::array<double, 4> q{};
  const double rg = m.gear_radius(), rate = 0.3, n = std::hypot(0.9, 0.3, 0.3);
  const double full = p.damping * rg * rate * 0.9 / n;  // x component of the force on the gear
  EXPECT_EQ(m.damping(false, 0.0, -1e-9, rate, q)[0], 0.0);
  EXPECT_NEAR(m.damping(false, 0.0, 1e-12 / rg, rate, q)[0], full * 1e-12 / p.damping_ramp, 1e-9 * std::abs(full));
  EXPECT_NEAR(m.damping(false, 0.0, 2e-6 / rg, rate, q)[0], full * 0.4, 1e-9 * std::abs(full));
  EXPECT_NEAR(m.damping(false, 0.0, 9e-6 / rg, rate, q)[0], full, 1e-9 * std::abs(full));
  p.damping_ramp = 0.0;
  EXPECT_NEAR(dg::SyntheticModel(p).damping(false, 0.0, 1e-12 / rg, rate, q)[0], full, 1e-9 * std::abs(full));
  p.damping_ramp = -1e-6;
  EXPECT_THROW(dg::SyntheticModel{p}, dg::Error);
}

}  // namespace
