// SPDX-License-Identifier: MIT
// The mesh-force plugin through its C ABI: analytic Jacobian against central finite differences,
// out-of-range policies, statics of the pinion moment, periodicity, and the bad-input list of
// issue 3 (each with its status code and a message). Expected values come from the synthetic
// model's closed form (bevelsim::diagram::SyntheticModel) or from the ABI's own definitions.
#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "bevelsim/diagram.hpp"
#include "bevelsim/mesh_force.h"
#include "hdf5_adapter.hpp"

namespace dg = bevelsim::diagram;
namespace fs = std::filesystem;

// GCC does not know that the replacements below pair malloc with free
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Counts operator new while g_count_allocations is set: the plugin's C++ runtime binds to these
// replacements (ELF interposition), so an allocation inside bvs_evaluate would show.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace
static void* counted_alloc(std::size_t n) noexcept {
  if (g_count_allocations) ++g_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new(std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

dg::SyntheticParams params() {
  dg::SyntheticParams p;
  p.teeth_pinion = 9;
  p.teeth_gear = 37;
  p.offset = 0.02;
  p.stiffness_harmonics = {{0.1, 0.3}, {0.03, -1.0}};
  p.te_harmonics = {{2e-5, 0.5}, {5e-6, 0.1}};
  p.te_per_pose = {0.5, -0.3, 0.2, 0.01};
  p.progression = 2000;
  p.damping = 2000;
  p.friction = 0.05;
  p.coast = true;
  p.backlash = 1e-4;
  p.mesh_point_per_pose = {dg::Vec3{1, 0, 0}, dg::Vec3{0, 0.7, 0}, dg::Vec3{0, 0, 1}, dg::Vec3{0, 0.01, -0.02}};
  p.line_of_action_per_pose = {dg::Vec3{0, 100, 0}, dg::Vec3{50, 0, 0}, dg::Vec3{0, 0, -80}, dg::Vec3{0.5, 0, 0}};
  p.n_phi = 24;
  p.n_te = 10;
  p.n_rate = 3;
  p.n_pose = {3, 3, 3, 3};
  p.pose_min = {-1e-4, -1e-4, -1e-4, -1e-3};
  p.pose_max = {1e-4, 1e-4, 1e-4, 1e-3};
  return p;
}

class Plugin : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("bevelsim_plugin_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    file_ = (dir_ / "synthetic.h5").string();
    dg::write(dg::SyntheticModel(params()).tabulate("test_mesh_force"), file_);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static bvs_instance* make(int32_t interp = BVS_INTERP_LINEAR, int32_t policy = BVS_RANGE_WARN,
                            const std::string& file = file_) {
    bvs_options o;
    bvs_options_init(&o);
    o.interpolation = interp;
    o.range_policy = policy;
    bvs_instance* inst = nullptr;
    const int32_t st = bvs_create(file.c_str(), &o, &inst);
    EXPECT_EQ(st, BVS_OK) << bvs_last_error(inst);
    return inst;
  }
  static std::string copy_to(const std::string& name) {
    const std::string p = (dir_ / name).string();
    fs::copy_file(file_, p, fs::copy_options::overwrite_existing);
    return p;
  }
  static inline fs::path dir_;
  static inline std::string file_;
};

bvs_input input(const std::array<double, BVS_NX>& x) {
  bvs_input in{};
  in.size = sizeof in;
  std::memcpy(in.x, x.data(), sizeof in.x);
  return in;
}

struct Eval {
  int32_t status;
  bvs_output out;
  std::vector<double> jac;
};

Eval eval(const bvs_instance* inst, const std::array<double, BVS_NX>& x, bool jac = false) {
  Eval e{};
  e.out.size = sizeof e.out;
  const bvs_input in = input(x);
  if (jac) e.jac.assign(BVS_NY * BVS_NX, 0.0);
  e.status = bvs_evaluate(inst, &in, &e.out, jac ? e.jac.data() : nullptr, jac ? e.jac.size() : 0);
  return e;
}

// a state in drive contact at a given approach
std::array<double, BVS_NX> state(const dg::SyntheticModel& m, double phi, double approach, double wP, double wG,
                                 std::array<double, 4> pose) {
  const double i = static_cast<double>(m.params().teeth_gear) / m.params().teeth_pinion;
  const double T = m.te_load_free(false, phi, pose);
  return {phi, phi / i - (T + approach), wP, wG, pose[0], pose[1], pose[2], pose[3]};
}

TEST_F(Plugin, VersionsAndStatusTexts) {
  EXPECT_EQ(bvs_abi_version(), BVS_ABI_VERSION);
  EXPECT_STREQ(bvs_version(), BVS_VERSION_STRING);
  EXPECT_NE(std::string(bvs_source_id()), "");
  EXPECT_STREQ(bvs_status_text(BVS_OK), "success");
  EXPECT_EQ(bvs_status_grade(BVS_WARN_OUT_OF_RANGE), BVS_GRADE_WARNING);
  EXPECT_EQ(bvs_status_grade(BVS_DISCARD_OUT_OF_RANGE), BVS_GRADE_DISCARD);
  EXPECT_EQ(bvs_status_grade(BVS_ERR_NONFINITE_INPUT), BVS_GRADE_ERROR);
  EXPECT_EQ(bvs_status_grade(BVS_ERR_INSTANCE_FAILED), BVS_GRADE_FATAL);
  EXPECT_STREQ(bvs_status_text(12345), "unknown status code");
}

// The Jacobian of the interpolant against central finite differences, to 1e-6 relative, at random
// points in drive and coast contact and with both interpolations. For the multilinear one the
// points keep a margin from the cell faces (the interpolant is smooth only inside a cell).
TEST_F(Plugin, JacobianMatchesCentralDifferences) {
  const dg::SyntheticModel m(params());
  const double pitch = 2 * std::numbers::pi / m.params().teeth_pinion;
  const double te_max = m.params().te_max > 0 ? m.params().te_max : 1e-4 / m.gear_radius();
  const double i = static_cast<double>(m.params().teeth_gear) / m.params().teeth_pinion;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0, 1);
  // steps: small against the cells
  const double h[BVS_NX] = {pitch / 24 * 1e-5, te_max * 1e-6, 1e-3, 1e-3, 1e-9, 1e-9, 1e-9, 1e-8};
  for (int32_t interp : {BVS_INTERP_LINEAR, BVS_INTERP_CUBIC}) {
    bvs_instance* inst = make(interp);
    int checked = 0;
    for (int s = 0; s < 60; ++s) {
      const bool coast = s % 3 == 2;
      std::array<double, 4> pose;
      for (int k = 0; k < 4; ++k) {
        // inside the pose cells: away from the nodes by at least 10 % of a cell
        const double lo = params().pose_min[k], hi = params().pose_max[k];
        const double c = 0.1 + 0.8 * u(rng);
        pose[k] = lo + (hi - lo) * (s % 2 ? 0.5 * c : 0.5 + 0.5 * c);
      }
      const double phi = pitch * ((s % 24) + 0.1 + 0.8 * u(rng)) / 24 + pitch * (s % 4);
      const double approach = te_max * (0.1 + 0.8 * u(rng));
      const double wP = 100 + 200 * u(rng), wG = wP / i + 0.3 * (u(rng) - 0.5);
      std::array<double, BVS_NX> x = state(m, phi, approach, wP, wG, pose);
      if (coast) x[BVS_X_PHI_GEAR] = phi / i - (m.te_load_free(true, phi, pose) - approach);
      const Eval e = eval(inst, x, true);
      ASSERT_GE(e.status, 0) << bvs_last_error(inst);
      ASSERT_EQ(e.out.contact, coast ? BVS_CONTACT_COAST : BVS_CONTACT_DRIVE);
      for (int j = 0; j < BVS_NX; ++j) {
        std::array<double, BVS_NX> xp = x, xm = x;
        xp[j] += h[j], xm[j] -= h[j];
        const Eval ep = eval(inst, xp), em = eval(inst, xm);
        if (ep.out.contact != e.out.contact || em.out.contact != e.out.contact) continue;
        for (int r = 0; r < BVS_NY; ++r) {
          const double fd = (ep.out.y[r] - em.out.y[r]) / (2 * h[j]);
          const double an = e.jac[static_cast<std::size_t>(r * BVS_NX + j)];
          // relative to the entry, with a floor relative to the row's largest entry times the
          // ratio of the steps (roundoff of the difference quotient)
          double row = 0;
          for (int k = 0; k < BVS_NX; ++k) row = std::max(row, std::abs(e.jac[static_cast<std::size_t>(r * BVS_NX + k)]) * h[k]);
          const double tol = 1e-6 * std::max(std::abs(an), std::abs(fd)) + 1e-7 * row / h[j];
          EXPECT_NEAR(an, fd, tol) << "d y[" << r << "] / d x[" << j << "], interpolation " << interp << ", point " << s;
          ++checked;
        }
      }
    }
    EXPECT_GT(checked, 5000);
    bvs_destroy(&inst);
  }
}

// No allocation inside evaluate (DESIGN.md, speed habits): neither by operator new nor by malloc
// (glibc's mallinfo2 counters do not move), on the OK, warning and error paths.
TEST_F(Plugin, EvaluateDoesNotAllocate) {
  const dg::SyntheticModel m(params());
  for (int32_t interp : {BVS_INTERP_LINEAR, BVS_INTERP_CUBIC}) {
    bvs_instance* inst = make(interp);
    std::vector<double> jac(BVS_NY * BVS_NX);
    std::vector<std::array<double, BVS_NX>> xs;
    for (int k = 0; k < 100; ++k) xs.push_back(state(m, 0.01 * k, 3e-4, 200, 50, {1e-5 * (k % 30), 0, 0, 0}));
    xs.push_back(state(m, 0.2, 3e-4, 0, 0, {1.0, 0, 0, 0}));  // clamped: a warning
    xs.back()[2] = std::nan("");                                // an error
    eval(inst, xs[0], true);  // first use of the thread-local error text happens before counting
    bvs_output out{};
    out.size = sizeof out;
    std::vector<bvs_input> ins;
    for (const auto& x : xs) ins.push_back(input(x));
    const auto before = mallinfo2();
    g_allocations = 0;
    g_count_allocations = true;
    for (int rep = 0; rep < 10; ++rep)
      for (const bvs_input& in : ins) bvs_evaluate(inst, &in, &out, rep % 2 ? jac.data() : nullptr, rep % 2 ? jac.size() : 0);
    g_count_allocations = false;
    const auto after = mallinfo2();
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_EQ(after.uordblks, before.uordblks);
    EXPECT_EQ(after.hblkhd, before.hblkhd);
    bvs_destroy(&inst);
  }
}

// Also for the misalignment α where the plugin takes sin/cos(Σ + α) from Σ's and α's series
// (|α| <= 1/32) and beyond (libm): with H far from zero (the lever of sin/cos(Σ + α) in the
// moment; outside the pose range, so the wrench is clamped, the statics exact all the same), the
// reference's std::sin and std::cos agree with those to rounding.
TEST_F(Plugin, PinionMomentIsStaticsOfTheGearWrench) {
  const dg::SyntheticModel m(params());
  bvs_instance* inst = make();
  for (const std::array<double, 4> pose : {std::array<double, 4>{3e-5, -2e-5, 4e-5, 2e-4}, {3e-5, 0.05, 4e-5, 0.03},
                                           {-3e-5, -0.05, 4e-5, -0.03125}, {0, 0.05, 0, 0.2}, {0, -0.05, 0, -1.0}}) {
    // φG for the approach at the pose the tables clamp to (so that the flank is in contact)
    std::array<double, 4> clamped;
    for (int k = 0; k < 4; ++k)
      clamped[k] = std::clamp(pose[k], params().pose_min[k], params().pose_max[k]);
    std::array<double, BVS_NX> x = state(m, 0.1, 5e-4, 0, 0, clamped);
    for (int k = 0; k < 4; ++k) x[4 + k] = pose[k];
    const Eval e = eval(inst, x);
    ASSERT_EQ(e.status, clamped == pose ? BVS_OK : BVS_WARN_OUT_OF_RANGE);
    ASSERT_EQ(e.out.contact, BVS_CONTACT_DRIVE);
    const double* y = e.out.y;
    const double E = params().offset, sig = params().shaft_angle + pose[3];
    const double OP[3] = {E + pose[0], pose[1] * std::sin(sig), pose[1] * std::cos(sig)};
    const double OG[3] = {0, 0, pose[2]};
    // moment of the pinion about O_P + moment of the gear about O_P = 0 (action and reaction)
    const double* F = y + BVS_Y_FORCE_GEAR;
    const double d[3] = {OG[0] - OP[0], OG[1] - OP[1], OG[2] - OP[2]};
    const double dxF[3] = {d[1] * F[2] - d[2] * F[1], d[2] * F[0] - d[0] * F[2], d[0] * F[1] - d[1] * F[0]};
    // rounding: a few 1e-16 of the terms' size (|d| |F| and the gear moment)
    const double scale = std::hypot(d[0], d[1], d[2]) * std::hypot(F[0], F[1], F[2]) +
                         std::hypot(y[BVS_Y_MOMENT_GEAR], y[BVS_Y_MOMENT_GEAR + 1], y[BVS_Y_MOMENT_GEAR + 2]);
    for (int c = 0; c < 3; ++c) {
      EXPECT_DOUBLE_EQ(y[BVS_Y_FORCE_PINION + c], -F[c]);
      EXPECT_NEAR(y[BVS_Y_MOMENT_PINION + c] + y[BVS_Y_MOMENT_GEAR + c] + dxF[c], 0.0, 1e-14 * scale)
          << "alpha = " << pose[3] << ", H = " << pose[1] << ", component " << c;
    }
    // the gear torque about its rotation axis is positive on the drive flank (the pinion drives it)
    const dg::Header h = m.header();
    double tq = 0;
    for (int c = 0; c < 3; ++c) tq += y[BVS_Y_MOMENT_GEAR + c] * h.gear_rotation_axis[static_cast<std::size_t>(c)];
    EXPECT_GT(tq, 0);
  }
  bvs_destroy(&inst);
}

TEST_F(Plugin, PeriodicInThePinionPitch) {
  const dg::SyntheticModel m(params());
  const double pitch = 2 * std::numbers::pi / m.params().teeth_pinion;
  const double i = static_cast<double>(m.params().teeth_gear) / m.params().teeth_pinion;
  bvs_instance* inst = make(BVS_INTERP_CUBIC);
  const std::array<double, BVS_NX> x = state(m, 0.05, 6e-4, 200, 200 / i, {0, 0, 0, 0});
  const Eval a = eval(inst, x);
  for (int k : {-3, 1, 7, 40}) {
    std::array<double, BVS_NX> xk = x;
    xk[0] += k * pitch;
    xk[1] += k * pitch / i;
    const Eval b = eval(inst, xk);
    for (int r = 0; r < 12; ++r) EXPECT_NEAR(b.out.y[r], a.out.y[r], 1e-9 * 5e4) << "k = " << k << ", y[" << r << "]";
  }
  bvs_destroy(&inst);
}

TEST_F(Plugin, OutOfRangePolicies) {
  const dg::SyntheticModel m(params());
  const double te_max = 1e-4 / m.gear_radius();
  // pose beyond its axis: clamped, flagged; status by the policy; never NaN
  std::array<double, BVS_NX> x = state(m, 0.1, 0.5 * te_max, 0, 0, {5e-3, 0, 0, 0});
  for (auto [policy, want] : {std::pair{BVS_RANGE_WARN, BVS_WARN_OUT_OF_RANGE}, std::pair{BVS_RANGE_QUIET, BVS_OK},
                              std::pair{BVS_RANGE_DISCARD, BVS_DISCARD_OUT_OF_RANGE}}) {
    bvs_instance* inst = make(BVS_INTERP_LINEAR, policy);
    const Eval e = eval(inst, x, true);
    EXPECT_EQ(e.status, want);
    EXPECT_TRUE(e.out.flags & BVS_FLAG_POSE_CLAMPED);
    for (double v : e.out.y) EXPECT_TRUE(std::isfinite(v));
    if (want != BVS_OK) {
      EXPECT_NE(std::string(bvs_last_error(inst)), "");
    }
    bvs_destroy(&inst);
  }
  // TEuL above the range: linear with the last stiffness (ΔF = slope of the last cell × Δte)
  bvs_instance* inst = make(BVS_INTERP_LINEAR, BVS_RANGE_QUIET);
  const std::array<double, 4> p0 = {0, 0, 0, 0};
  const Eval e1 = eval(inst, state(m, 0.0, 1.0 * te_max, 0, 0, p0));
  const Eval e2 = eval(inst, state(m, 0.0, 1.5 * te_max, 0, 0, p0));
  const Eval e3 = eval(inst, state(m, 0.0, 2.0 * te_max, 0, 0, p0));
  EXPECT_TRUE(e2.out.flags & BVS_FLAG_TE_EXTRAPOLATED);
  for (int c = 0; c < 6; ++c)
    EXPECT_NEAR(e3.out.y[BVS_Y_FORCE_GEAR + c] - e2.out.y[BVS_Y_FORCE_GEAR + c],
                e2.out.y[BVS_Y_FORCE_GEAR + c] - e1.out.y[BVS_Y_FORCE_GEAR + c], 1e-9 * 1e5);
  const double hte = te_max / (params().n_te - 1);
  const auto s_last = m.spring(false, 0.0, te_max, p0), s_prev = m.spring(false, 0.0, te_max - hte, p0);
  const double slope = (s_last[0] - s_prev[0]) / hte;
  EXPECT_NEAR(e2.out.y[BVS_Y_FORCE_GEAR] - e1.out.y[BVS_Y_FORCE_GEAR], slope * 0.5 * te_max, 1e-6 * std::abs(s_last[0]));
  // separation: TEuL below first contact, inside the backlash: zero wrench, no contact
  const Eval e4 = eval(inst, state(m, 0.2, -0.5 * params().backlash / m.gear_radius(), 0, 0, p0));
  EXPECT_EQ(e4.out.contact, BVS_CONTACT_NONE);
  for (int r = 0; r < 12; ++r) EXPECT_EQ(e4.out.y[r], 0.0);
  bvs_destroy(&inst);
}

TEST_F(Plugin, BadInputEachWithStatusAndMessage) {
  struct Case {
    std::string name, file;
    int32_t status;
    std::string in_message;
  };
  std::vector<Case> cases;
  cases.push_back({"missing file", (dir_ / "no-such.h5").string(), BVS_ERR_FILE_OPEN, "no such file"});
  {  // truncated file
    const std::string p = copy_to("truncated.h5");
    fs::resize_file(p, fs::file_size(p) / 2);
    cases.push_back({"truncated file", p, BVS_ERR_FILE_OPEN, "truncated.h5"});
  }
  {  // wrong major version
    const std::string p = copy_to("version.h5");
    bevelsim::h5::File f = bevelsim::h5::File::open_write(p);
    bevelsim::h5::remove_attr(f, "/", "format_version");
    bevelsim::h5::write_attr(f, "/", "format_version", std::vector<int>{2, 0});
    f.flush_and_close();
    cases.push_back({"wrong major version", p, BVS_ERR_FILE_VERSION, "major version 2"});
  }
  {  // axis not monotone
    const std::string p = copy_to("monotone.h5");
    bevelsim::h5::File f = bevelsim::h5::File::open_write(p);
    bevelsim::h5::remove(f, "/drive/spring/te");
    std::vector<double> te(static_cast<std::size_t>(params().n_te));
    for (std::size_t k = 0; k < te.size(); ++k) te[k] = 1e-4 * static_cast<double>(k);
    std::swap(te[3], te[4]);
    bevelsim::h5::write_dataset(f, "/drive/spring/te", {te.size()}, te.data(), false);
    f.flush_and_close();
    cases.push_back({"axis not monotone", p, BVS_ERR_FILE_FORMAT, "/drive/spring/te"});
  }
  {  // NaN in values
    const std::string p = copy_to("nan.h5");
    dg::DiagramSet s = dg::read(file_);
    s.drive.spring.values[77] = std::nan("");
    bevelsim::h5::File f = bevelsim::h5::File::open_write(p);
    bevelsim::h5::remove(f, "/drive/spring/values");
    bevelsim::h5::write_dataset(f, "/drive/spring/values", s.drive.spring.shape(), s.drive.spring.values.data(), true);
    bevelsim::h5::write_attr(f, "/drive/spring/values", "components", std::string("Fx,Fy,Fz,Mx,My,Mz"));
    bevelsim::h5::write_attr(f, "/drive/spring/values", "units", std::string("N,N,N,N*m,N*m,N*m"));
    f.flush_and_close();
    cases.push_back({"NaN in values", p, BVS_ERR_FILE_FORMAT, "/drive/spring/values: non-finite value nan"});
  }
  {  // mismatched shape
    const std::string p = copy_to("shape.h5");
    bevelsim::h5::File f = bevelsim::h5::File::open_write(p);
    bevelsim::h5::remove(f, "/drive/te_load_free/values");
    std::vector<double> v(24 * 3, 0.0);
    bevelsim::h5::write_dataset(f, "/drive/te_load_free/values", {24, 3}, v.data(), false);
    f.flush_and_close();
    cases.push_back({"mismatched shape", p, BVS_ERR_FILE_FORMAT, "/drive/te_load_free/values: shape (24,3)"});
  }
  {  // missing required part
    const std::string p = copy_to("missing.h5");
    bevelsim::h5::File f = bevelsim::h5::File::open_write(p);
    bevelsim::h5::remove(f, "/drive/spring");
    f.flush_and_close();
    cases.push_back({"missing spring diagram", p, BVS_ERR_FILE_FORMAT, "/drive/spring"});
  }
  {  // not a diagram file at all
    const std::string p = (dir_ / "text.h5").string();
    std::ofstream(p) << "hello\n";
    cases.push_back({"not HDF5", p, BVS_ERR_FILE_OPEN, "not a readable HDF5 file"});
  }
  for (const Case& c : cases) {
    bvs_instance* inst = nullptr;
    const int32_t st = bvs_create(c.file.c_str(), nullptr, &inst);
    EXPECT_EQ(st, c.status) << c.name << ": " << bvs_last_error(inst);
    ASSERT_NE(inst, nullptr) << c.name;
    EXPECT_NE(std::string(bvs_last_error(inst)).find(c.in_message), std::string::npos)
        << c.name << ": message '" << bvs_last_error(inst) << "' lacks '" << c.in_message << "'";
    // a failed instance refuses evaluation with a status, no crash
    bvs_output out{};
    out.size = sizeof out;
    const bvs_input in = input({});
    EXPECT_EQ(bvs_evaluate(inst, &in, &out, nullptr, 0), BVS_ERR_INSTANCE_FAILED) << c.name;
    bvs_destroy(&inst);
    EXPECT_EQ(inst, nullptr);
  }

  // NULL pointers
  bvs_instance* inst = nullptr;
  EXPECT_EQ(bvs_create(file_.c_str(), nullptr, nullptr), BVS_ERR_NULL_ARGUMENT);
  EXPECT_NE(std::string(bvs_last_error(nullptr)).find("out is NULL"), std::string::npos);
  EXPECT_EQ(bvs_create(nullptr, nullptr, &inst), BVS_ERR_NULL_ARGUMENT);
  EXPECT_NE(std::string(bvs_last_error(inst)).find("path is NULL"), std::string::npos);
  bvs_destroy(&inst);
  bvs_destroy(nullptr);
  inst = make();
  bvs_output out{};
  out.size = sizeof out;
  bvs_input in = input({0.1, 0.02, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(bvs_evaluate(nullptr, &in, &out, nullptr, 0), BVS_ERR_NULL_ARGUMENT);
  EXPECT_EQ(bvs_evaluate(inst, nullptr, &out, nullptr, 0), BVS_ERR_NULL_ARGUMENT);
  EXPECT_NE(std::string(bvs_last_error(inst)).find("in is NULL"), std::string::npos);
  EXPECT_EQ(bvs_evaluate(inst, &in, nullptr, nullptr, 0), BVS_ERR_NULL_ARGUMENT);
  EXPECT_EQ(bvs_get_info(inst, nullptr), BVS_ERR_NULL_ARGUMENT);

  // wrong struct sizes
  in.size = 8;
  EXPECT_EQ(bvs_evaluate(inst, &in, &out, nullptr, 0), BVS_ERR_STRUCT_SIZE);
  EXPECT_NE(std::string(bvs_last_error(inst)).find("in->size is 8"), std::string::npos);
  in.size = sizeof in;
  out.size = 16;
  EXPECT_EQ(bvs_evaluate(inst, &in, &out, nullptr, 0), BVS_ERR_STRUCT_SIZE);
  out.size = sizeof out;
  std::vector<double> jac(BVS_NX * 5);
  EXPECT_EQ(bvs_evaluate(inst, &in, &out, jac.data(), jac.size()), BVS_ERR_STRUCT_SIZE);
  bvs_options o;
  bvs_options_init(&o);
  o.size = 4;
  bvs_instance* bad = nullptr;
  EXPECT_EQ(bvs_create(file_.c_str(), &o, &bad), BVS_ERR_STRUCT_SIZE);
  EXPECT_NE(std::string(bvs_last_error(bad)).find("options->size is 4"), std::string::npos);
  bvs_destroy(&bad);
  bvs_options_init(&o);
  o.interpolation = 2;
  EXPECT_EQ(bvs_create(file_.c_str(), &o, &bad), BVS_ERR_BAD_OPTION);
  bvs_destroy(&bad);
  bvs_options_init(&o);
  o.teeth_pinion = 10;
  EXPECT_EQ(bvs_create(file_.c_str(), &o, &bad), BVS_ERR_MISMATCH);
  EXPECT_NE(std::string(bvs_last_error(bad)).find("tooth numbers 9/37"), std::string::npos);
  bvs_destroy(&bad);
  bvs_info info{};
  info.size = 3;
  EXPECT_EQ(bvs_get_info(inst, &info), BVS_ERR_STRUCT_SIZE);

  // NaN and Inf inputs: an error status and zero outputs (and Jacobian)
  jac.assign(BVS_NX * BVS_NY, 7.0);
  for (int j = 0; j < BVS_NX; ++j)
    for (double bad_value : {std::nan(""), double{INFINITY}, -double{INFINITY}}) {
      bvs_input b = input({0.1, 0.02, 100, 24, 0, 0, 0, 0});
      b.x[j] = bad_value;
      out.y[3] = 1.0;
      EXPECT_EQ(bvs_evaluate(inst, &b, &out, jac.data(), jac.size()), BVS_ERR_NONFINITE_INPUT);
      for (double v : out.y) EXPECT_EQ(v, 0.0);
      for (double v : jac) EXPECT_EQ(v, 0.0);
      EXPECT_NE(std::string(bvs_last_error(inst)).find("x[" + std::to_string(j) + "]"), std::string::npos);
    }
  // a valid call works after all of that
  EXPECT_GE(bvs_evaluate(inst, &in, &out, nullptr, 0), 0);
  bvs_destroy(&inst);
}

}  // namespace

// A damping diagram written pose-fixed (one node per pose axis, `synth --damping-pose-fixed`)
// holds for every pose: inside the spring diagram's pose range no clamp flag, status OK.
TEST_F(Plugin, PoseFixedDampingSetsNoClampFlag) {
  dg::SyntheticParams p = params();
  p.damping_full_pose = false;
  const std::string f = (dir_ / "damping_pose_fixed.h5").string();
  const dg::SyntheticModel m(p);
  dg::write(m.tabulate("pose-fixed damping"), f);
  bvs_instance* inst = make(BVS_INTERP_LINEAR, BVS_RANGE_WARN, f);
  const std::array<double, 4> pose = {5e-5, -3e-5, 2e-5, 4e-4};  // inside the spring's pose axes
  const Eval e = eval(inst, state(m, 0.1, 2e-5, 100.0, 100.0 / (37.0 / 9.0) + 0.5, pose));
  EXPECT_EQ(e.status, BVS_OK) << bvs_last_error(inst);
  EXPECT_EQ(e.out.flags & BVS_FLAG_POSE_CLAMPED, 0u);
  EXPECT_EQ(e.out.contact, BVS_CONTACT_DRIVE);
  // outside the spring's pose range the flag still comes
  const Eval o = eval(inst, state(m, 0.1, 2e-5, 100.0, 100.0 / (37.0 / 9.0), {3e-4, 0, 0, 0}));
  EXPECT_NE(o.out.flags & BVS_FLAG_POSE_CLAMPED, 0u);
  bvs_destroy(&inst);
}

// The plugin locates each input once a call for all its diagrams, and the single-node pose axes of a
// pose-fixed damping diagram once at creation. Its wrench on the gear, multilinear, equals the
// tables' own Grid::eval (every axis located by itself) at the same φ, approach and rate, on both
// flanks: the approach from TELf (its grid), the rate from dTELf/dφ.
TEST_F(Plugin, LocatedOnceEqualsGridEval) {
  dg::SyntheticParams p = params();
  p.damping_full_pose = false;
  const dg::SyntheticModel m(p);
  const dg::DiagramSet set = m.tabulate("pose-fixed damping");
  const std::string f = (dir_ / "damping_pose_fixed_eval.h5").string();
  dg::write(set, f);
  bvs_instance* inst = make(BVS_INTERP_LINEAR, BVS_RANGE_QUIET, f);
  bvs_info info{};
  info.size = sizeof info;
  ASSERT_EQ(bvs_get_info(inst, &info), BVS_OK);
  using P = dg::Policy;
  const P te_pol[5] = {P::periodic, P::clamp, P::clamp, P::clamp, P::clamp};
  const P sp_pol[6] = {P::periodic, P::extrapolate, P::clamp, P::clamp, P::clamp, P::clamp};
  const P da_pol[7] = {P::periodic, P::extrapolate, P::extrapolate, P::clamp, P::clamp, P::clamp, P::clamp};
  struct Flank {
    dg::Grid te, spring, damping;
    double sigma;
  };
  const Flank fl[2] = {{dg::Grid(set.drive.te_load_free, te_pol, info.pitch, dg::Order::linear),
                        dg::Grid(set.drive.spring, sp_pol, info.pitch, dg::Order::linear),
                        dg::Grid(*set.drive.damping, da_pol, info.pitch, dg::Order::linear), 1.0},
                       {dg::Grid(set.coast->te_load_free, te_pol, info.pitch, dg::Order::linear),
                        dg::Grid(set.coast->spring, sp_pol, info.pitch, dg::Order::linear),
                        dg::Grid(*set.coast->damping, da_pol, info.pitch, dg::Order::linear), -1.0}};
  const double te_max = info.te_loaded_max;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  int checked[2] = {0, 0};
  for (int n = 0; n < 200; ++n) {
    const int side = n % 2;  // drive, coast
    const Flank& g = fl[side];
    const double phi = 40 * info.pitch * (u(rng) - 0.3);
    std::array<double, 4> pose;
    for (int k = 0; k < 4; ++k) pose[k] = info.pose_min[k] + (info.pose_max[k] - info.pose_min[k]) * u(rng);
    // TELf of the flank's table, then φG for an approach of 5–95 % of the TEuL range
    double T, gT[5];
    const double xt[5] = {phi, pose[0], pose[1], pose[2], pose[3]};
    g.te.eval(xt, &T, gT);
    const double approach = (0.05 + 0.9 * u(rng)) * te_max;
    const double wP = 150 + 100 * u(rng), wG = wP / info.ratio + 0.4 * (u(rng) - 0.5);
    const std::array<double, BVS_NX> x = {phi, phi / info.ratio - (T + g.sigma * approach), wP, wG,
                                          pose[0], pose[1], pose[2], pose[3]};
    const Eval e = eval(inst, x);
    ASSERT_EQ(e.status, BVS_OK) << bvs_last_error(inst);
    ASSERT_EQ(e.out.contact, side == 0 ? BVS_CONTACT_DRIVE : BVS_CONTACT_COAST) << "n = " << n;
    // the reference: the plugin's own definitions of the approach and its rate
    const double te_loaded = phi / info.ratio - x[1] - T;
    const double rate = wP / info.ratio - wG - gT[0] * wP;
    const double xs[6] = {phi, g.sigma * te_loaded, pose[0], pose[1], pose[2], pose[3]};
    const double xd[7] = {phi, g.sigma * te_loaded, g.sigma * rate, pose[0], pose[1], pose[2], pose[3]};
    double S[6], D[6];
    g.spring.eval(xs, S);
    g.damping.eval(xd, D);
    double scale = 0;
    for (int c = 0; c < 6; ++c) scale = std::max(scale, std::abs(S[c] + D[c]));
    for (int c = 0; c < 3; ++c) {
      // (TELf from the value kernel there, the gradient's here: the approach may differ by rounding)
      EXPECT_NEAR(e.out.y[BVS_Y_FORCE_GEAR + c], S[c] + D[c], 1e-12 * scale) << "n = " << n << ", F" << c;
      EXPECT_NEAR(e.out.y[BVS_Y_MOMENT_GEAR + c], S[3 + c] + D[3 + c], 1e-12 * scale) << "n = " << n << ", M" << c;
    }
    ++checked[side];
  }
  EXPECT_EQ(checked[0], 100);
  EXPECT_EQ(checked[1], 100);
  bvs_destroy(&inst);
}

// bvs_info grows by appending: a host of the first layout (up to te_loaded_max) still gets its
// fields and nothing beyond them is written; a current host also gets the rotation axes of the file.
TEST_F(Plugin, InfoAppendedFieldsAndFirstLayout) {
  bvs_instance* inst = make();
  const dg::Header h = dg::SyntheticModel(params()).header();
  bvs_info full;
  std::memset(&full, 0, sizeof full);
  full.size = sizeof full;
  ASSERT_EQ(bvs_get_info(inst, &full), BVS_OK);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(full.pinion_rotation_axis[k], h.pinion_rotation_axis[static_cast<std::size_t>(k)]);
    EXPECT_EQ(full.gear_rotation_axis[k], h.gear_rotation_axis[static_cast<std::size_t>(k)]);
  }
  bvs_info old;
  std::memset(&old, 0x5A, sizeof old);  // sentinel bytes beyond the first layout
  old.size = static_cast<uint32_t>(offsetof(bvs_info, pinion_rotation_axis));
  ASSERT_EQ(bvs_get_info(inst, &old), BVS_OK);
  EXPECT_EQ(old.teeth_pinion, full.teeth_pinion);
  EXPECT_EQ(old.te_loaded_max, full.te_loaded_max);
  const unsigned char* tail = reinterpret_cast<const unsigned char*>(&old) + offsetof(bvs_info, pinion_rotation_axis);
  for (std::size_t b = 0; b < sizeof old - offsetof(bvs_info, pinion_rotation_axis); ++b) EXPECT_EQ(tail[b], 0x5A);
  bvs_info small;
  small.size = static_cast<uint32_t>(offsetof(bvs_info, te_loaded_max));
  EXPECT_EQ(bvs_get_info(inst, &small), BVS_ERR_STRUCT_SIZE);
  bvs_destroy(&inst);
}
