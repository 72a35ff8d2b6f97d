// SPDX-License-Identifier: MIT
// libbevelsim_mesh.so: the C ABI of include/bevelsim/mesh_force.h over the diagram reader and
// the interpolation of src/diagram. The mechanical model is the paper's (DESIGN.md, steps 1–7).
#include "bevelsim/mesh_force.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <new>
#include <numbers>
#include <string>

#include "bevelsim/diagram.hpp"

#ifndef BVS_SOURCE_ID
#define BVS_SOURCE_ID "unknown"
#endif

namespace dg = bevelsim::diagram;
using dg::Vec3;

namespace {

constexpr std::size_t kMinOptions = sizeof(bvs_options);  // first released layouts
constexpr std::size_t kMinInput = sizeof(bvs_input);
constexpr std::size_t kMinOutput = sizeof(bvs_output);
constexpr std::size_t kMinInfo = offsetof(bvs_info, pinion_rotation_axis);  // the first layout

// The inputs a grid axis can interpolate over. Axes of different grids over the same input that
// interpolate alike (Grid::same_axis) share one location per call: a slot.
enum Input { kInPhi, kInDelta, kInRate, kInV, kInH, kInG, kInAlpha };
constexpr int kTeInputs[5] = {kInPhi, kInV, kInH, kInG, kInAlpha};
constexpr int kSpringInputs[6] = {kInPhi, kInDelta, kInV, kInH, kInG, kInAlpha};
constexpr int kDampingInputs[7] = {kInPhi, kInDelta, kInRate, kInV, kInH, kInG, kInAlpha};
constexpr int kMaxSlots = 6 * dg::Grid::kMaxAxes;

struct Slotted {
  dg::Grid grid;
  int slot[dg::Grid::kMaxAxes] = {};
};

struct FlankGrids {
  Slotted te, spring, damping;
  bool has_damping = false;
  double contact_from = 0;  // first node of the spring diagram's te axis
  // pose axes of the damping diagram that are varied (more than one node); a damping diagram
  // written pose-fixed (one node) holds for every pose and sets no clamp flag
  unsigned damping_pose_mask = 0;
};

// How a slot is located on every call: its grid's axis, the input, its slot, and whether it is φ
// (more derivative weights)
struct SlotPlan {
  const dg::Grid* grid;
  int axis, input, slot;
  bool phi;
};

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

thread_local const bvs_instance* tl_inst = nullptr;
thread_local char tl_msg[512];
thread_local const char* tl_text = nullptr;  // tl_msg, or a static text (no formatting on hot paths)

}  // namespace

struct bvs_instance {
  int32_t failed = 0;  // the status of a failed create, 0 when usable
  int nslots = 0;
  int slot_input[kMaxSlots] = {};
  const dg::Grid* slot_grid[kMaxSlots] = {};
  int slot_axis[kMaxSlots] = {};
  // The per-call plan, made at creation: the slots located at the start (φ and the pose), those
  // located once TELf is known (the approach, then its rate: rate_from on), and the fixed ones,
  // numbered last (nvaried on): single-node axes that only damping diagrams use as pose axes, where
  // the outside bit is not looked at (damping_pose_mask), so that their supports, located once,
  // hold for every call.
  SlotPlan first[kMaxSlots] = {}, later[kMaxSlots] = {};
  int nfirst = 0, nlater = 0, rate_from = 0, nvaried = 0;
  dg::Grid::Support fixed_sup[kMaxSlots] = {};  // slot nvaried + i
  std::string create_error;
  dg::DiagramSet set;
  FlankGrids drive, coast;
  bool has_coast = false;
  bvs_options opt{};
  double ratio = 1, pitch = 1;
  double offset = 0, shaft_angle = 0;
  double sin_shaft = 0, cos_shaft = 1;  // of shaft_angle
  Vec3 slide_p{}, slide_g{};  // tangential velocity of the mesh point per unit ωP, ωG
};

namespace {

// The supports of one evaluation: each slot located once per call, as soon as its input is known
// (φ and the pose at the start, the approach and its rate once TELf is known), for all the grids
// over it; a grid then only gathers the pointers to its axes' supports. Levels of derivative
// weights: φ needs dTELf/dφ always and the Hessian row with a Jacobian.
class Locator {
 public:
  Locator(const bvs_instance* inst, bool jac) : inst_(inst), phi_level_(jac ? 2 : 1), level_(jac ? 1 : 0) {}
  /// Locates the slots over φ and the pose at xin[their input] (xin by Input); the fixed slots
  /// point to their supports located at creation.
  void locate_pose(const double* xin) noexcept {
    const bvs_instance& inst = *inst_;
    // (read once: the calls might change memory, for all the compiler knows)
    const int n = inst.nfirst, nv = inst.nvaried, nf = inst.nslots - nv;
    for (int i = 0; i < n; ++i) {
      const SlotPlan& p = inst.first[i];
      p.grid->locate(p.axis, xin[p.input], sup_[p.slot], p.phi ? phi_level_ : level_);
      of_slot_[p.slot] = &sup_[p.slot];
    }
    for (int i = 0; i < nf; ++i) of_slot_[nv + i] = &inst.fixed_sup[i];
  }
  /// Locates the slots over the approach and, with `rate`, over its rate.
  void locate_approach(const double* xin, bool rate) noexcept {
    const bvs_instance& inst = *inst_;
    const int n = rate ? inst.nlater : inst.rate_from;
    for (int i = 0; i < n; ++i) {
      const SlotPlan& p = inst.later[i];
      p.grid->locate(p.axis, xin[p.input], sup_[p.slot], level_);
      of_slot_[p.slot] = &sup_[p.slot];
    }
  }
  /// The supports of grid g's axes (their inputs located).
  const dg::Grid::Support* const* at(const Slotted& g) noexcept {
    // (of_slot_: &sup_[s] without the multiplication by sizeof(Support) on every axis of every grid)
    const int n = g.grid.axes();
#pragma GCC unroll 8
    for (int k = 0; k < n; ++k) ptr_[k] = of_slot_[g.slot[k]];
    return ptr_;
  }

 private:
  const bvs_instance* inst_;
  int phi_level_, level_;
  dg::Grid::Support sup_[kMaxSlots];
  const dg::Grid::Support* of_slot_[kMaxSlots];
  const dg::Grid::Support* ptr_[dg::Grid::kMaxAxes];
};

// sin and cos of Σ + α: Σ's at creation, and α's by their Taylor series where |α| <= 1/32 (a pose's
// misalignment is milliradians), libm's beyond; the series stop at α⁷ and α⁶, their remainders
// (α⁹/9!, α⁸/8!) below 3e-17, so the two agree to rounding (a few 1e-16) at a tenth of the cost
void sincos_shaft(const bvs_instance& inst, double al, double& s, double& c) noexcept {
  if (!(std::abs(al) <= 0.03125)) {
    s = std::sin(inst.shaft_angle + al), c = std::cos(inst.shaft_angle + al);
    return;
  }
  const double a2 = al * al;
  const double sa = al * (1 + a2 * (-1.0 / 6 + a2 * (1.0 / 120 - a2 * (1.0 / 5040))));
  const double ca = 1 + a2 * (-0.5 + a2 * (1.0 / 24 - a2 * (1.0 / 720)));
  s = inst.sin_shaft * ca + inst.cos_shaft * sa;
  c = inst.cos_shaft * ca - inst.sin_shaft * sa;
}

int32_t set_static(const bvs_instance* inst, int32_t status, const char* text) {
  tl_inst = inst;
  tl_text = text;
  return status;
}

int32_t set_error(const bvs_instance* inst, int32_t status, const char* fmt, ...) {
  tl_inst = inst;
  tl_text = tl_msg;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(tl_msg, sizeof tl_msg, fmt, ap);
  va_end(ap);
  return status;
}

int32_t fail_create(bvs_instance* inst, int32_t status, const std::string& msg) {
  inst->failed = status;
  inst->create_error = msg;
  return status;
}

void build_flank(FlankGrids& g, const dg::Flank& fl, double pitch, dg::Order order) {
  using P = dg::Policy;
  const P te_pol[5] = {P::periodic, P::clamp, P::clamp, P::clamp, P::clamp};
  const P sp_pol[6] = {P::periodic, P::extrapolate, P::clamp, P::clamp, P::clamp, P::clamp};
  const P da_pol[7] = {P::periodic, P::extrapolate, P::extrapolate, P::clamp, P::clamp, P::clamp, P::clamp};
  g.te.grid = dg::Grid(fl.te_load_free, te_pol, pitch, order);
  g.spring.grid = dg::Grid(fl.spring, sp_pol, pitch, order);
  g.contact_from = fl.spring.axes[1].nodes.front();
  g.has_damping = fl.damping.has_value();
  if (g.has_damping) {
    g.damping.grid = dg::Grid(*fl.damping, da_pol, pitch, order);
    for (int k = 3; k < 7; ++k)
      if (fl.damping->axes[static_cast<std::size_t>(k)].nodes.size() > 1) g.damping_pose_mask |= 1u << k;
  }
}

int32_t create(const char* path, const bvs_options* options, bvs_instance* inst) {
  bvs_options_init(&inst->opt);
  if (path == nullptr) return fail_create(inst, BVS_ERR_NULL_ARGUMENT, "bvs_create: path is NULL");
  if (options != nullptr) {
    if (options->size < kMinOptions)
      return fail_create(inst, BVS_ERR_STRUCT_SIZE,
                         "bvs_create: options->size is " + std::to_string(options->size) + ", expected at least " +
                             std::to_string(kMinOptions) + " (call bvs_options_init)");
    std::memcpy(&inst->opt, options, kMinOptions);
    inst->opt.size = sizeof(bvs_options);
  }
  const bvs_options& o = inst->opt;
  if (o.interpolation != BVS_INTERP_LINEAR && o.interpolation != BVS_INTERP_CUBIC)
    return fail_create(inst, BVS_ERR_BAD_OPTION,
                       "bvs_create: options->interpolation = " + std::to_string(o.interpolation) +
                           " (allowed: 1 linear, 3 cubic)");
  if (o.range_policy < BVS_RANGE_WARN || o.range_policy > BVS_RANGE_DISCARD)
    return fail_create(inst, BVS_ERR_BAD_OPTION,
                       "bvs_create: options->range_policy = " + std::to_string(o.range_policy) + " (allowed: 0, 1, 2)");
  if (o.teeth_pinion < 0 || o.teeth_gear < 0 || !(o.ratio >= 0) || !std::isfinite(o.ratio))
    return fail_create(inst, BVS_ERR_BAD_OPTION, "bvs_create: expected tooth numbers and ratio must be >= 0 and finite");
  try {
    inst->set = dg::read(path);
  } catch (const dg::Error& e) {
    const int32_t st = e.kind() == dg::ErrorKind::open      ? BVS_ERR_FILE_OPEN
                       : e.kind() == dg::ErrorKind::version ? BVS_ERR_FILE_VERSION
                                                            : BVS_ERR_FILE_FORMAT;
    return fail_create(inst, st, e.what());
  }
  const dg::Header& h = inst->set.header;
  if ((o.teeth_pinion && o.teeth_pinion != h.teeth_pinion) || (o.teeth_gear && o.teeth_gear != h.teeth_gear))
    return fail_create(inst, BVS_ERR_MISMATCH,
                       std::string(path) + ": tooth numbers " + std::to_string(h.teeth_pinion) + "/" +
                           std::to_string(h.teeth_gear) + ", the host expects " + std::to_string(o.teeth_pinion) + "/" +
                           std::to_string(o.teeth_gear));
  if (o.ratio > 0 && std::abs(o.ratio - h.ratio) > 1e-9 * h.ratio)
    return fail_create(inst, BVS_ERR_MISMATCH,
                       std::string(path) + ": ratio " + std::to_string(h.ratio) + ", the host expects " + std::to_string(o.ratio));
  inst->ratio = h.ratio;
  inst->pitch = 2 * std::numbers::pi / h.teeth_pinion;
  inst->offset = h.offset;
  inst->shaft_angle = h.shaft_angle;
  inst->sin_shaft = std::sin(h.shaft_angle);
  inst->cos_shaft = std::cos(h.shaft_angle);
  const dg::Order order = o.interpolation == BVS_INTERP_CUBIC ? dg::Order::cubic : dg::Order::linear;
  build_flank(inst->drive, inst->set.drive, inst->pitch, order);
  inst->has_coast = inst->set.coast.has_value();
  if (inst->has_coast) build_flank(inst->coast, *inst->set.coast, inst->pitch, order);
  // the grids hold their own copies of the values
  for (dg::Flank* fl : {&inst->set.drive, inst->has_coast ? &*inst->set.coast : nullptr}) {
    if (fl == nullptr) continue;
    std::vector<double>().swap(fl->te_load_free.values);
    std::vector<double>().swap(fl->spring.values);
    if (fl->damping) std::vector<double>().swap(fl->damping->values);
  }
  auto assign = [inst](Slotted& g, const int* inputs) {
    for (int k = 0; k < g.grid.axes(); ++k) {
      int s = 0;
      while (s < inst->nslots && !(inst->slot_input[s] == inputs[k] && g.grid.same_axis(k, *inst->slot_grid[s], inst->slot_axis[s])))
        ++s;
      if (s == inst->nslots) {
        inst->slot_input[s] = inputs[k], inst->slot_grid[s] = &g.grid, inst->slot_axis[s] = k;
        ++inst->nslots;
      }
      g.slot[k] = s;
    }
  };
  for (FlankGrids* g : {&inst->drive, inst->has_coast ? &inst->coast : nullptr}) {
    if (g == nullptr) continue;
    assign(g->te, kTeInputs);
    assign(g->spring, kSpringInputs);
    if (g->has_damping) assign(g->damping, kDampingInputs);
  }
  // the plan of the calls (see bvs_instance): a slot is fixed when its axis has one node and every
  // grid over it is a damping diagram that has it as a pose axis
  bool varied_use[kMaxSlots] = {};
  for (const FlankGrids* g : {&inst->drive, inst->has_coast ? &inst->coast : nullptr}) {
    if (g == nullptr) continue;
    for (int k = 0; k < g->te.grid.axes(); ++k) varied_use[g->te.slot[k]] = true;
    for (int k = 0; k < g->spring.grid.axes(); ++k) varied_use[g->spring.slot[k]] = true;
    if (g->has_damping)
      for (int k = 0; k < g->damping.grid.axes(); ++k)
        if (k < 3 || g->damping.grid.front(k) != g->damping.grid.back(k)) varied_use[g->damping.slot[k]] = true;
  }
  // renumbered: the varied slots first, in their order, then the fixed ones
  int renum[kMaxSlots];
  {
    int next = 0;
    for (bool varied : {true, false})
      for (int s = 0; s < inst->nslots; ++s)
        if (varied_use[s] == varied) renum[s] = next++;
    int input[kMaxSlots], axis[kMaxSlots];
    const dg::Grid* grid[kMaxSlots];
    std::memcpy(input, inst->slot_input, sizeof input);
    std::memcpy(axis, inst->slot_axis, sizeof axis);
    std::memcpy(grid, inst->slot_grid, sizeof grid);
    for (int s = 0; s < inst->nslots; ++s)
      inst->slot_input[renum[s]] = input[s], inst->slot_grid[renum[s]] = grid[s], inst->slot_axis[renum[s]] = axis[s];
    for (FlankGrids* g : {&inst->drive, inst->has_coast ? &inst->coast : nullptr}) {
      if (g == nullptr) continue;
      for (Slotted* sl : {&g->te, &g->spring, g->has_damping ? &g->damping : nullptr})
        if (sl != nullptr)
          for (int k = 0; k < sl->grid.axes(); ++k) sl->slot[k] = renum[sl->slot[k]];
    }
    for (int s = 0; s < inst->nslots; ++s) inst->nvaried += varied_use[s] ? 1 : 0;
  }
  for (int s = 0; s < inst->nslots; ++s) {
    const SlotPlan p{inst->slot_grid[s], inst->slot_axis[s], inst->slot_input[s], s, inst->slot_input[s] == kInPhi};
    if (s >= inst->nvaried) {
      const int i = s - inst->nvaried;
      p.grid->locate(p.axis, p.grid->front(p.axis), inst->fixed_sup[i], 2);
    } else if (p.input != kInDelta && p.input != kInRate) {
      inst->first[inst->nfirst++] = p;
    }
  }
  for (int in : {kInDelta, kInRate}) {
    if (in == kInRate) inst->rate_from = inst->nlater;
    for (int s = 0; s < inst->nvaried; ++s)
      if (inst->slot_input[s] == in)
        inst->later[inst->nlater++] = {inst->slot_grid[s], inst->slot_axis[s], in, s, false};
  }
  // sliding speed at the mean mesh point, nominal pose
  const Vec3 m = h.mean_mesh_point, n = h.mean_normal;
  const Vec3 rp = {m[0] - h.offset, m[1], m[2]};
  const Vec3 a = cross(h.pinion_rotation_axis, rp), b = cross(h.gear_rotation_axis, m);
  const double an = dot(a, n), bn = dot(b, n);
  for (int c = 0; c < 3; ++c) inst->slide_p[c] = a[c] - an * n[c], inst->slide_g[c] = b[c] - bn * n[c];
  return BVS_OK;
}

const char* const kInputNames[BVS_NX] = {"phi_pinion", "phi_gear", "omega_pinion", "omega_gear", "V", "H", "G", "alpha"};

}  // namespace

extern "C" {

BVS_API int32_t bvs_abi_version(void) { return BVS_ABI_VERSION; }
BVS_API const char* bvs_version(void) { return BVS_VERSION_STRING; }
BVS_API const char* bvs_source_id(void) { return BVS_SOURCE_ID; }

BVS_API const char* bvs_status_text(int32_t status) {
  switch (status) {
#define BVS_TEXT_(name, value, grade, text) \
  case value:                               \
    return text;
    BVS_STATUS_LIST(BVS_TEXT_)
#undef BVS_TEXT_
    default:
      return "unknown status code";
  }
}

BVS_API int32_t bvs_status_grade(int32_t status) {
  switch (status) {
#define BVS_GRADE_(name, value, grade, text) \
  case value:                                \
    return grade;
    BVS_STATUS_LIST(BVS_GRADE_)
#undef BVS_GRADE_
    default:
      return BVS_GRADE_FATAL;
  }
}

BVS_API void bvs_options_init(bvs_options* options) {
  if (options == nullptr) return;
  std::memset(options, 0, sizeof *options);
  options->size = sizeof *options;
  options->interpolation = BVS_INTERP_LINEAR;
  options->range_policy = BVS_RANGE_WARN;
}

BVS_API int32_t bvs_create(const char* path, const bvs_options* options, bvs_instance** out) {
  if (out == nullptr) return set_error(nullptr, BVS_ERR_NULL_ARGUMENT, "bvs_create: out is NULL");
  *out = nullptr;
  bvs_instance* inst = new (std::nothrow) bvs_instance;
  if (inst == nullptr) return set_error(nullptr, BVS_ERR_OUT_OF_MEMORY, "bvs_create: out of memory");
  if (tl_inst == inst) tl_inst = nullptr, tl_text = nullptr;  // a recycled address
  *out = inst;
  try {
    return create(path, options, inst);
  } catch (const std::bad_alloc&) {
    return fail_create(inst, BVS_ERR_OUT_OF_MEMORY, "bvs_create: out of memory reading the diagram file");
  } catch (const std::exception& e) {
    return fail_create(inst, BVS_ERR_INTERNAL, std::string("bvs_create: internal error: ") + e.what());
  } catch (...) {
    return fail_create(inst, BVS_ERR_INTERNAL, "bvs_create: internal error");
  }
}

BVS_API void bvs_destroy(bvs_instance** inst) {
  if (inst == nullptr || *inst == nullptr) return;
  if (tl_inst == *inst) tl_inst = nullptr, tl_text = nullptr;
  delete *inst;
  *inst = nullptr;
}

BVS_API const char* bvs_last_error(const bvs_instance* inst) {
  if (tl_inst == inst && tl_text != nullptr) return tl_text;
  if (inst != nullptr && inst->failed) return inst->create_error.c_str();
  return "";
}

BVS_API int32_t bvs_pose_from_displacement(const bvs_instance* inst, const double u[6], double dx[BVS_NX],
                                           double* jac) {
  if (dx != nullptr) std::memset(dx, 0, sizeof(double) * BVS_NX);
  if (jac != nullptr) std::memset(jac, 0, sizeof(double) * BVS_NX * 6);
  if (inst == nullptr || u == nullptr || dx == nullptr)
    return set_error(inst, BVS_ERR_NULL_ARGUMENT, "bvs_pose_from_displacement: inst, u or dx is NULL");
  if (inst->failed)
    return set_error(inst, BVS_ERR_INSTANCE_FAILED, "bvs_pose_from_displacement: the instance failed at creation: %s",
                     inst->create_error.c_str());
  for (int j = 0; j < 6; ++j)
    if (!std::isfinite(u[j]))
      return set_error(inst, BVS_ERR_NONFINITE_INPUT, "bvs_pose_from_displacement: u[%d] is %g", j, u[j]);
  const double S = inst->shaft_angle, sS = std::sin(S), cS = std::cos(S), E = inst->offset;
  if (std::abs(sS) < 1e-6)
    return set_error(inst, BVS_ERR_MISMATCH, "bvs_pose_from_displacement: shaft angle %g rad: parallel axes", S);
  const dg::Header& h = inst->set.header;
  // drive senses of the two rotations against the axis directions p = (0, sin S, cos S) and z
  const double sp = h.pinion_rotation_axis[1] * sS + h.pinion_rotation_axis[2] * cS;
  const double sg = h.gear_rotation_axis[2];
  // The linear map M (dx = M u), first order in the displacement (see the header):
  //   rotation r = rx x + rp p + rz z  (x, p, z not orthogonal): rp = ry / sin S, rz = rz - ry cot S;
  //   the part about z through O_P = a turn of the whole pinion about the gear axis (the gear turns by
  //   -rz relative to it) plus the translation -rz z x O_P = -E rz y;
  //   t' = t - E rz y;  V = t'x,  H = t'y / sin S,  G = -t'z + t'y cot S,  alpha = -rx.
  double M[BVS_NX][6] = {};
  const double cot = cS / sS;
  // rp and rz' as rows over u = (tx, ty, tz, rx, ry, rz)
  const double rp[6] = {0, 0, 0, 0, 1 / sS, 0};
  const double rzp[6] = {0, 0, 0, 0, -cot, 1};
  double ty[6] = {0, 1, 0, 0, 0, 0};  // t'y = ty - E rz'
  for (int j = 0; j < 6; ++j) ty[j] -= E * rzp[j];
  for (int j = 0; j < 6; ++j) {
    M[BVS_X_PHI_PINION][j] = sp * rp[j];
    M[BVS_X_PHI_GEAR][j] = -sg * rzp[j];
    M[BVS_X_H][j] = ty[j] / sS;
    M[BVS_X_G][j] = ty[j] * cot;
  }
  M[BVS_X_V][0] = 1;
  M[BVS_X_G][2] = -1;
  M[BVS_X_ALPHA][3] = -1;
  for (int i = 0; i < BVS_NX; ++i) {
    double v = 0;
    for (int j = 0; j < 6; ++j) v += M[i][j] * u[j];
    dx[i] = v;
    if (jac != nullptr)
      for (int j = 0; j < 6; ++j) jac[i * 6 + j] = M[i][j];
  }
  return BVS_OK;
}

BVS_API int32_t bvs_get_info(const bvs_instance* inst, bvs_info* info) {
  if (inst == nullptr || info == nullptr) return set_error(inst, BVS_ERR_NULL_ARGUMENT, "bvs_get_info: NULL argument");
  if (info->size < kMinInfo)
    return set_error(inst, BVS_ERR_STRUCT_SIZE, "bvs_get_info: info->size is %u, expected at least %zu",
                     static_cast<unsigned>(info->size), kMinInfo);
  if (inst->failed) return set_error(inst, BVS_ERR_INSTANCE_FAILED, "bvs_get_info: the instance failed at creation");
  bvs_info r;
  std::memset(&r, 0, sizeof r);
  r.size = info->size;
  const dg::Header& h = inst->set.header;
  r.teeth_pinion = h.teeth_pinion;
  r.teeth_gear = h.teeth_gear;
  r.has_coast = inst->has_coast ? 1 : 0;
  r.has_damping = (inst->drive.has_damping ? 1 : 0) | (inst->has_coast && inst->coast.has_damping ? 2 : 0);
  r.format_major = h.format_major;
  r.format_minor = h.format_minor;
  r.interpolation = inst->opt.interpolation;
  r.ratio = inst->ratio;
  r.pitch = inst->pitch;
  r.shaft_angle = h.shaft_angle;
  r.offset = h.offset;
  const auto& sp = inst->set.drive.spring;
  for (int k = 0; k < 4; ++k) {
    r.pose_min[k] = sp.axes[static_cast<std::size_t>(2 + k)].nodes.front();
    r.pose_max[k] = sp.axes[static_cast<std::size_t>(2 + k)].nodes.back();
  }
  r.te_loaded_max = sp.axes[1].nodes.back();
  for (int k = 0; k < 3; ++k) {
    r.pinion_rotation_axis[k] = h.pinion_rotation_axis[static_cast<std::size_t>(k)];
    r.gear_rotation_axis[k] = h.gear_rotation_axis[static_cast<std::size_t>(k)];
  }
  // the fields both sides know: a host built against the first layout gets just those
  std::memcpy(info, &r, std::min<std::size_t>(info->size, sizeof r));
  return BVS_OK;
}

BVS_API int32_t bvs_evaluate(const bvs_instance* inst, const bvs_input* in, bvs_output* out, double* jac,
                             size_t njac) {
  if (out == nullptr) return set_error(inst, BVS_ERR_NULL_ARGUMENT, "bvs_evaluate: out is NULL");
  if (out->size < kMinOutput)
    return set_error(inst, BVS_ERR_STRUCT_SIZE, "bvs_evaluate: out->size is %u, expected at least %zu",
                     static_cast<unsigned>(out->size), kMinOutput);
  const uint32_t out_size = out->size;
  std::memset(out, 0, kMinOutput);
  out->size = out_size;
  const size_t jac_rows = jac ? njac / BVS_NX : 0;
  if (jac && (njac % BVS_NX != 0 || jac_rows < 12))
    return set_error(inst, BVS_ERR_STRUCT_SIZE, "bvs_evaluate: njac = %zu, expected a multiple of %d and at least %d",
                     njac, BVS_NX, 12 * BVS_NX);
  if (jac) std::memset(jac, 0, njac * sizeof(double));
  if (inst == nullptr) return set_error(inst, BVS_ERR_NULL_ARGUMENT, "bvs_evaluate: inst is NULL");
  if (in == nullptr) return set_error(inst, BVS_ERR_NULL_ARGUMENT, "bvs_evaluate: in is NULL");
  if (in->size < kMinInput)
    return set_error(inst, BVS_ERR_STRUCT_SIZE, "bvs_evaluate: in->size is %u, expected at least %zu",
                     static_cast<unsigned>(in->size), kMinInput);
  if (inst->failed)
    return set_error(inst, BVS_ERR_INSTANCE_FAILED, "bvs_evaluate: the instance failed at creation: %s",
                     inst->create_error.c_str());
  const double* x = in->x;
  // one test for all the inputs (x − x is NaN exactly where x is not finite), then which one
  double probe = 0;
  for (int j = 0; j < BVS_NX; ++j) probe += x[j] - x[j];
  if (probe != 0)
    for (int j = 0; j < BVS_NX; ++j)
      if (!std::isfinite(x[j]))
        return set_error(inst, BVS_ERR_NONFINITE_INPUT, "bvs_evaluate: input x[%d] (%s) is %g", j, kInputNames[j], x[j]);

  const double inv_i = 1.0 / inst->ratio;
  const double phiP = x[BVS_X_PHI_PINION], wP = x[BVS_X_OMEGA_PINION], wG = x[BVS_X_OMEGA_GEAR];
  const double V = x[BVS_X_V], H = x[BVS_X_H], G = x[BVS_X_G], al = x[BVS_X_ALPHA];
  const bool want_jac = jac != nullptr;

  // 1. total TE; 2.–3. the load-free TE of the flank (φ is reduced to one pitch by the grid)
  const double te_total = phiP / inst->ratio - x[BVS_X_PHI_GEAR];
  // the interpolated inputs, by Input; the approach and its rate once TELf is known
  double xin[7] = {phiP, 0, 0, V, H, G, al};
  Locator loc(inst, want_jac);
  loc.locate_pose(xin);
  // TELf and dTELf/dφ (the rate needs it); with a Jacobian its gradient and the Hessian row of φ
  auto load_free_te = [&](const Slotted& g, double& t, double* gt, double* ht) {
    const auto* sup = loc.at(g);
    return want_jac ? g.grid.eval_at(sup, &t, gt, ht) : g.grid.eval_at_d0(sup, &t, gt);
  };
  double T, gT[5] = {}, hT[5] = {};
  unsigned out_te = load_free_te(inst->drive.te, T, gT, hT);
  const FlankGrids* fl = nullptr;
  double sigma = 1;  // +1 drive, −1 coast: approach δ = σ (TEtotal − TELf)
  if (te_total - T > inst->drive.contact_from) {
    fl = &inst->drive;
    out->contact = BVS_CONTACT_DRIVE;
  } else if (inst->has_coast) {
    double Tc, gTc[5] = {}, hTc[5] = {};
    const unsigned oc = load_free_te(inst->coast.te, Tc, gTc, hTc);
    if (Tc - te_total > inst->coast.contact_from) {
      fl = &inst->coast;
      sigma = -1;
      out->contact = BVS_CONTACT_COAST;
      T = Tc, out_te = oc;
      std::memcpy(gT, gTc, sizeof gT);
      if (want_jac) std::memcpy(hT, hTc, sizeof hT);
    }
  }
  // 4. loaded TE and its rate
  const double te_loaded = te_total - T;
  const double rate_total = wP * inv_i - wG - gT[0] * wP;  // dTEuL/dt
  unsigned flags = (out_te & 0x1Eu) ? unsigned{BVS_FLAG_POSE_CLAMPED} : 0u;

  double W[6] = {0, 0, 0, 0, 0, 0};
  // With a Jacobian: the partials of W along the diagrams' inputs φ, δ, dδ/dt and the pose, the
  // spring's and the damping's summed (the chain rule to x once, in 8.); not formed without one.
  struct Partials {
    double phi[6], delta[6], rate[6], pose[6][4];
  } pW;
  if (want_jac) pW = Partials{};
  if (fl != nullptr) {
    // 5. spring diagram at (φ, δ, pose)
    const double delta = sigma * te_loaded;
    xin[kInDelta] = delta;
    xin[kInRate] = sigma * rate_total;
    loc.locate_approach(xin, fl->has_damping);
    double S[6], gS[6 * 6];
    const unsigned os = fl->spring.grid.eval_at(loc.at(fl->spring), S, want_jac ? gS : nullptr);
    if (os & 0x2u) flags |= BVS_FLAG_TE_EXTRAPOLATED;
    if (os & 0x3Cu) flags |= BVS_FLAG_POSE_CLAMPED;
    for (int c = 0; c < 6; ++c) W[c] = S[c];
    if (want_jac)
      for (int c = 0; c < 6; ++c) {
        const double* g = gS + c * 6;
        pW.phi[c] = g[0], pW.delta[c] = g[1];
        for (int j = 0; j < 4; ++j) pW.pose[c][j] = g[2 + j];
      }
    // 6. damping diagram at (φ, δ, dδ/dt, pose)
    if (fl->has_damping) {
      double Dv[6], gD[6 * 7];
      const unsigned od = fl->damping.grid.eval_at(loc.at(fl->damping), Dv, want_jac ? gD : nullptr);
      if (od & 0x2u) flags |= BVS_FLAG_TE_EXTRAPOLATED;
      if (od & 0x4u) flags |= BVS_FLAG_RATE_EXTRAPOLATED;
      if (od & fl->damping_pose_mask) flags |= BVS_FLAG_POSE_CLAMPED;
      for (int c = 0; c < 6; ++c) W[c] += Dv[c];
      if (want_jac)
        for (int c = 0; c < 6; ++c) {
          const double* g = gD + c * 7;
          pW.phi[c] += g[0], pW.delta[c] += g[1], pW.rate[c] = sigma * g[2];
          for (int j = 0; j < 4; ++j) pW.pose[c][j] += g[3 + j];
        }
    } else {
      flags |= BVS_FLAG_NO_DAMPING;
    }
  }
  // 7. the wrench on the gear and, by statics, on the pinion
  double sa, ca;
  sincos_shaft(*inst, al, sa, ca);
  const Vec3 d = {-inst->offset - V, -H * sa, G - H * ca};  // O_G − O_P
  const Vec3 Fg = {W[0], W[1], W[2]};
  const Vec3 dxF = cross(d, Fg);
  double* y = out->y;
  for (int c = 0; c < 3; ++c) {
    y[BVS_Y_FORCE_GEAR + c] = W[c];
    y[BVS_Y_MOMENT_GEAR + c] = W[3 + c];
    y[BVS_Y_FORCE_PINION + c] = -W[c];
    y[BVS_Y_MOMENT_PINION + c] = -W[3 + c] - dxF[c];
  }
  y[BVS_Y_TE_TOTAL] = te_total;
  y[BVS_Y_TE_LOAD_FREE] = T;
  y[BVS_Y_TE_LOADED] = te_loaded;
  y[BVS_Y_TE_RATE] = rate_total;
  double ws[3];
  for (int c = 0; c < 3; ++c) ws[c] = wP * inst->slide_p[c] - wG * inst->slide_g[c];
  const double vs = std::sqrt(ws[0] * ws[0] + ws[1] * ws[1] + ws[2] * ws[2]);
  y[BVS_Y_SLIDING_SPEED] = vs;
  out->flags = flags;

  if (want_jac) {
    // 8. the Jacobian: ∂TELf/∂x, ∂δ/∂x and ∂(dδ/dt)/∂x, then ∂W/∂x by the chain rule
    double dTE[BVS_NX] = {inv_i, -1, 0, 0, 0, 0, 0, 0};
    double dT[BVS_NX] = {}, drate[BVS_NX] = {}, ddelta[BVS_NX];
    dT[0] = gT[0];
    for (int j = 0; j < 4; ++j) dT[4 + j] = gT[1 + j];
    drate[0] = -hT[0] * wP;
    drate[2] = inv_i - gT[0];
    drate[3] = -1;
    for (int j = 0; j < 4; ++j) drate[4 + j] = -hT[1 + j] * wP;
    for (int j = 0; j < BVS_NX; ++j) ddelta[j] = sigma * (dTE[j] - dT[j]);
    double dW[6][BVS_NX];  // ∂W/∂x (zero out of contact: pW is)
    for (int c = 0; c < 6; ++c) {
      for (int j = 0; j < BVS_NX; ++j) dW[c][j] = pW.delta[c] * ddelta[j] + pW.rate[c] * drate[j];
      dW[c][0] += pW.phi[c];
      for (int j = 0; j < 4; ++j) dW[c][4 + j] += pW.pose[c][j];
    }
    const size_t rows = jac_rows < size_t{BVS_NY} ? jac_rows : size_t{BVS_NY};
    double J[BVS_NY][BVS_NX];  // every row written below (the sliding speed's: zero but two)
    // ∂d/∂x: zero but the columns V, H, G, α
    Vec3 dd[BVS_NX] = {};
    dd[BVS_X_V] = {-1, 0, 0};
    dd[BVS_X_H] = {0, -sa, -ca};
    dd[BVS_X_G] = {0, 0, 1};
    dd[BVS_X_ALPHA] = {0, -H * ca, H * sa};
    for (int j = 0; j < BVS_NX; ++j) {
      const Vec3 dF = {dW[0][j], dW[1][j], dW[2][j]};
      const Vec3 t1 = j >= BVS_X_V ? cross(dd[j], Fg) : Vec3{}, t2 = cross(d, dF);
      for (int c = 0; c < 3; ++c) {
        J[BVS_Y_FORCE_GEAR + c][j] = dW[c][j];
        J[BVS_Y_MOMENT_GEAR + c][j] = dW[3 + c][j];
        J[BVS_Y_FORCE_PINION + c][j] = -dW[c][j];
        J[BVS_Y_MOMENT_PINION + c][j] = -dW[3 + c][j] - t1[c] - t2[c];
      }
      J[BVS_Y_TE_TOTAL][j] = dTE[j];
      J[BVS_Y_TE_LOAD_FREE][j] = dT[j];
      J[BVS_Y_TE_LOADED][j] = dTE[j] - dT[j];
      J[BVS_Y_TE_RATE][j] = drate[j];
      J[BVS_Y_SLIDING_SPEED][j] = 0;
    }
    if (vs > 0) {
      J[BVS_Y_SLIDING_SPEED][BVS_X_OMEGA_PINION] = dot({ws[0], ws[1], ws[2]}, inst->slide_p) / vs;
      J[BVS_Y_SLIDING_SPEED][BVS_X_OMEGA_GEAR] = -dot({ws[0], ws[1], ws[2]}, inst->slide_g) / vs;
    }
    std::memcpy(jac, J, rows * BVS_NX * sizeof(double));
  }

  if (flags & (BVS_FLAG_POSE_CLAMPED | BVS_FLAG_TE_EXTRAPOLATED | BVS_FLAG_RATE_EXTRAPOLATED)) {
    switch (inst->opt.range_policy) {
      case BVS_RANGE_QUIET:
        return BVS_OK;
      case BVS_RANGE_DISCARD:
        return set_static(inst, BVS_DISCARD_OUT_OF_RANGE,
                          "bvs_evaluate: input outside the tabulated range; see bvs_output.flags (range_policy discard)");
      default:
        return set_static(inst, BVS_WARN_OUT_OF_RANGE,
                          "bvs_evaluate: input outside the tabulated range, clamped or extrapolated; see bvs_output.flags");
    }
  }
  return BVS_OK;
}

}  // extern "C"
