// Blade profiles and cradle machine kinematics (flank.hpp), against closed-form geometry.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "bevelsim/error.hpp"
#include "bevelsim/flank.hpp"

namespace bevelsim::flank {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Blade straight_blade(double angle_deg, double rp, double re) {
  Blade b;
  b.blade_angle = angle_deg * kDeg;
  b.point_radius = rp;
  b.edge_radius = re;
  return b;
}

// The nominal line rho = rp + sigma h tan(a) (sigma +1 outside, -1 inside), h = -z.
double line_rho(const Blade& b, bool outside, double h) {
  return b.point_radius + (outside ? 1.0 : -1.0) * h * std::tan(b.blade_angle);
}

TEST(BladeProfile, StraightBladeLiesOnItsLineAndTheEdgeRadiusIsTangentToTipPlaneAndLine) {
  for (bool outside : {true, false}) {
    const Blade b = straight_blade(20.0, 0.090, 0.001);
    const BladeProfile p(b, outside);
    // main part: on the nominal line, normal perpendicular to it, pointing to the blade side
    for (double s : {0.0, 0.002, 0.01}) {
      const ProfilePoint q = p.at(s);
      EXPECT_NEAR(q.rho, line_rho(b, outside, -q.z), 1e-13) << s;
      EXPECT_NEAR(std::hypot(q.n_rho, q.n_z), 1.0, 1e-14);
      const ProfilePoint q2 = p.at(s + 1e-6);
      EXPECT_NEAR((q2.rho - q.rho) * q.n_rho + (q2.z - q.z) * q.n_z, 0.0, 1e-15);
      // normal points away from the material: toward smaller rho for the outside blade
      EXPECT_LT((outside ? 1.0 : -1.0) * q.n_rho, 0.0);
    }
    // tip: on the tip plane with the normal (0, -1); edge circle of radius re
    const ProfilePoint tip = p.at(p.s_min());
    EXPECT_NEAR(tip.z, 0.0, 1e-15);
    EXPECT_NEAR(tip.n_z, -1.0, 1e-14);
    // arc length of the edge radius: re (90 deg - a)
    EXPECT_NEAR(p.s_min(), -b.edge_radius * (std::numbers::pi / 2 - b.blade_angle), 1e-15);
    // C1 at s = 0
    // (over ds = 2e-12 a point moves by <= ds, the arc's normal turns by ds / re)
    const ProfilePoint a = p.at(-1e-12), c = p.at(1e-12);
    EXPECT_NEAR(a.rho, c.rho, 2e-12);
    EXPECT_NEAR(a.n_rho, c.n_rho, 3e-9);
    EXPECT_NEAR(a.n_z, c.n_z, 3e-9);
    // the edge-radius centre is at distance re from every arc point
    const ProfilePoint m = p.at(0.5 * p.s_min());
    const double cr = m.rho + b.edge_radius * m.n_rho, cz = m.z + b.edge_radius * m.n_z;
    EXPECT_NEAR(cz, -b.edge_radius, 1e-14);
    EXPECT_NEAR(std::hypot(tip.rho - cr, tip.z - cz), b.edge_radius, 1e-14);
    // height inversion
    for (double h : {0.0002, 0.0005, 0.003}) EXPECT_NEAR(-p.at(p.s_at_height(h)).z, h, 1e-13);
  }
}

TEST(BladeProfile, ToppremAndFlankremRemoveMaterialByTheirAngles) {
  Blade b = straight_blade(22.0, 0.0875, 0.0008);
  b.toprem_angle = 3.0 * kDeg;
  b.toprem_depth = 0.003;
  b.flankrem_angle = 2.0 * kDeg;
  b.flankrem_height = 0.009;
  for (bool outside : {true, false}) {
    const double sg = outside ? 1.0 : -1.0;
    const BladeProfile p(b, outside);
    // below the Toprem depth the blade stands out into the material by (hT - h)(tan a - tan(a - dT))
    const double h = 0.0015;
    const double expect_t = (b.toprem_depth - h) * (std::tan(b.blade_angle) - std::tan(b.blade_angle - b.toprem_angle));
    EXPECT_NEAR(sg * (p.at(p.s_at_height(h)).rho - line_rho(b, outside, h)), expect_t, 1e-12);
    // between the two: on the nominal line
    EXPECT_NEAR(p.at(p.s_at_height(0.006)).rho, line_rho(b, outside, 0.006), 1e-12);
    // above the Flankrem height: out by (h - hF)(tan(a + dF) - tan a)
    const double h2 = 0.012;
    const double expect_f = (h2 - b.flankrem_height) * (std::tan(b.blade_angle + b.flankrem_angle) - std::tan(b.blade_angle));
    EXPECT_NEAR(sg * (p.at(p.s_at_height(h2)).rho - line_rho(b, outside, h2)), expect_f, 1e-12);
    EXPECT_EQ(p.at(p.s_at_height(h)).part, ProfilePoint::Part::toprem);
    EXPECT_EQ(p.at(p.s_at_height(h2)).part, ProfilePoint::Part::flankrem);
  }
}

// Rb > 0: centre on the work side (a relief toward the tip); Rb < 0: on the blade side (a convex blade, material
// added toward the tip), the same formulas with the signed radius.
TEST(BladeProfile, CurvedBladeIsACircleTangentToTheNominalLineAtTheTip) {
  for (double radius : {0.5, -0.3})
  for (bool outside : {true, false}) {
    Blade b = straight_blade(20.0, 0.089, 0.001);
    b.curvature_radius = radius;
    SCOPED_TRACE(radius);
    const double sg = outside ? 1.0 : -1.0;
    const BladeProfile p(b, outside);
    // centre: tip point + Rb * (normal toward the work) = (rp + Rb sg cos a, Rb sin a)
    const double cr = b.point_radius + b.curvature_radius * sg * std::cos(b.blade_angle);
    const double cz = b.curvature_radius * std::sin(b.blade_angle);
    for (double h : {0.003, 0.008, 0.014}) {
      const ProfilePoint q = p.at(p.s_at_height(h));
      EXPECT_NEAR(std::hypot(q.rho - cr, q.z - cz), std::abs(b.curvature_radius), 1e-12);
      // bends into the material: the relief from the line grows like h^2 / (2 Rb cos^3 a) (to first order)
      const double dev = sg * (q.rho - line_rho(b, outside, h)) * std::cos(b.blade_angle);
      const double arc = h / std::cos(b.blade_angle);
      EXPECT_NEAR(dev, arc * arc / (2.0 * b.curvature_radius), 0.02 * arc * arc / (2.0 * std::abs(b.curvature_radius)));
      // normal along the radius of the circle, out of the material (away from the centre's side... into the blade)
      EXPECT_NEAR(q.n_rho, (q.rho - cr) / b.curvature_radius, 1e-10);
    }
    const ProfilePoint tip = p.at(p.s_min());
    EXPECT_NEAR(tip.z, 0.0, 1e-14);
    EXPECT_NEAR(tip.n_z, -1.0, 1e-12);
  }
}

TEST(BladeProfile, RejectsBladesThatCannotExist) {
  Blade b = straight_blade(20.0, 0.09, 0.001);
  b.toprem_angle = 2.0 * kDeg;
  b.toprem_depth = 0.0002;  // ends inside the edge radius
  EXPECT_THROW(BladeProfile(b, true), InputError);
  EXPECT_THROW(BladeProfile(straight_blade(95.0, 0.09, 0.001), true), InputError);
  EXPECT_THROW(BladeProfile(straight_blade(20.0, -0.01, 0.001), false), InputError);
}

MachineSettings some_settings() {
  MachineSettings m;
  m.radial_setting = 0.08;
  m.cradle_angle = 55.0 * kDeg;
  m.tilt = 4.0 * kDeg;
  m.swivel = -30.0 * kDeg;
  m.machine_root_angle = 68.0 * kDeg;
  m.machine_center_to_back = 0.004;
  m.sliding_base = -0.002;
  m.blank_offset = 0.011;
  m.ratio_of_roll = 1.12;
  m.modified_roll = {0.05, -0.2};
  m.helical_motion = {0.001, 0.0005};
  m.radial_motion = {-0.002};
  m.tilt_motion = {0.01};
  return m;
}

Cutter milling_cutter() {
  Cutter c;
  c.nominal_radius = 0.0889;
  c.inside = straight_blade(20.0, 0.0875, 0.001);
  c.outside = straight_blade(20.0, 0.0903, 0.001);
  return c;
}

TEST(Machine, ExactDerivativesAgreeWithCentralDifferences) {
  Cutter c = milling_cutter();
  c.process = CuttingProcess::face_hobbing;
  c.blade_groups = 5;
  const Machine m(some_settings(), c, 41);
  const double dq = 0.07, th = 0.3, h = 1e-5;
  const Eigen::Matrix<double, 3, 4> d = m.d_cutter_in_blank_d_roll(dq, th);
  const Eigen::Matrix<double, 3, 4> dt = m.d_cutter_in_blank_d_theta(dq, th);
  const Eigen::Matrix<double, 3, 4> fd = (m.cutter_in_blank(dq + h, th).matrix() - m.cutter_in_blank(dq - h, th).matrix()).topRows<3>() / (2 * h);
  const Eigen::Matrix<double, 3, 4> fdt = (m.cutter_in_blank(dq, th + h).matrix() - m.cutter_in_blank(dq, th - h).matrix()).topRows<3>() / (2 * h);
  EXPECT_LT((d - fd).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((dt - fdt).cwiseAbs().maxCoeff(), 1e-8);
  // the indexing of face hobbing: dphi/dtheta = -z0 / z (the work indexes against the cutter)
  EXPECT_NEAR(m.work_rotation(dq, th + 1.0) - m.work_rotation(dq, th), -5.0 / 41.0, 1e-15);
}

TEST(Machine, PitchConeRollsWithoutSlipOnThePlaneCrownGear) {
  // Cutter frame = cradle frame (no radial setting, tilt or swivel): a point of the cradle plane on the
  // line of the work cone generator (+x_m) has no velocity relative to the work when the ratio of roll is
  // 1 / sin(gm) (the pitch cone of angle gm rolls on the crown-gear plane; Litvin & Fuentes, Gear
  // Geometry and Applied Theory, 2nd ed., sec. 18 — crown-gear generation).
  MachineSettings s;
  s.machine_root_angle = 30.0 * kDeg;
  s.ratio_of_roll = 1.0 / std::sin(s.machine_root_angle);
  s.radial_setting = 0.0;
  const Machine m(s, milling_cutter(), 30);
  for (double R : {0.05, 0.1}) {
    const Eigen::Vector4d pt(R, 0.0, 0.0, 1.0);
    const Eigen::Vector3d v = m.d_cutter_in_blank_d_roll(0.0, 0.0) * pt;
    EXPECT_LT(v.norm(), 1e-15 * R) << R;
    // the point lies on the work cone of half angle gm
    const Eigen::Vector3d p = m.cutter_in_blank(0.0, 0.0) * pt.head<3>();
    EXPECT_NEAR(std::atan2(std::hypot(p.x(), p.y()), p.z()), s.machine_root_angle, 1e-14);
  }
  // a point off that line slides
  const Eigen::Vector3d v = m.d_cutter_in_blank_d_roll(0.0, 0.0) * Eigen::Vector4d(0.1, 0.02, 0.0, 1.0);
  EXPECT_GT(v.norm(), 1e-3);
}

TEST(Machine, MirroredMachineMakesTheMirrorImage) {
  const MachineSettings s = some_settings();
  const Machine left(s, milling_cutter(), 41), right(mirrored(s), milling_cutter(), 41);
  const Eigen::DiagonalMatrix<double, 3> M(1.0, -1.0, 1.0);
  for (double dq : {-0.2, 0.0, 0.15}) {
    const Eigen::Vector3d rt(0.085, 0.01, -0.004);
    const Eigen::Vector3d pl = left.cutter_in_blank(dq, 0.4) * rt;
    const Eigen::Vector3d pr = right.cutter_in_blank(-dq, -0.4) * (M * rt);
    EXPECT_LT((M * pl - pr).norm(), 1e-14) << dq;
  }
}

}  // namespace
}  // namespace bevelsim::flank
