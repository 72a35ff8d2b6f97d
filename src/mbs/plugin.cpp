// The mesh-force plugin as an outside host sees it: dlopen, the C ABI of mesh_force.h, nothing else.
#include <dlfcn.h>

#include <cmath>
#include <cstring>

#include "bevelsim/mbs.hpp"
#include "bevelsim/mesh_force.h"
#include "bevelsim/units.hpp"

namespace bevelsim::mbs {

struct MeshPlugin::Api {
  bvs_abi_version_fn abi_version = nullptr;
  bvs_options_init_fn options_init = nullptr;
  bvs_create_fn create = nullptr;
  bvs_destroy_fn destroy = nullptr;
  bvs_evaluate_fn evaluate = nullptr;
  bvs_last_error_fn last_error = nullptr;
  bvs_get_info_fn get_info = nullptr;
  bvs_status_text_fn status_text = nullptr;
};

namespace {
template <class F>
F symbol(void* handle, const char* name, const std::string& lib, const SourceLocation& where) {
  void* p = dlsym(handle, name);
  if (!p)
    throw InputError(where, "mesh.plugin", lib, std::string("the library has no symbol ") + name +
                                                    ": not a bevelsim mesh-force plugin");
  F f;
  std::memcpy(&f, &p, sizeof f);
  return f;
}
double dot(const std::array<double, 3>& a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
}  // namespace

MeshPlugin::MeshPlugin(const Scenario::Mesh& mesh, const std::filesystem::path& default_library)
    : api_(std::make_unique<Api>()) {
  library_ = (mesh.plugin.empty() ? default_library : mesh.plugin).string();
  const SourceLocation& wp = mesh.where_plugin;
  handle_ = dlopen(library_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* e = dlerror();
    throw InputError(wp, "mesh.plugin", library_, std::string("cannot load the mesh-force plugin: ") + (e ? e : "?"),
                     "a path to libbevelsim_mesh.so, or empty for the bundled one");
  }
  api_->abi_version = symbol<bvs_abi_version_fn>(handle_, "bvs_abi_version", library_, wp);
  if (api_->abi_version() != BVS_ABI_VERSION)
    throw InputError(wp, "mesh.plugin", library_,
                     "plugin ABI version " + std::to_string(api_->abi_version()) + " is not the one this host was built for",
                     std::to_string(BVS_ABI_VERSION));
  api_->options_init = symbol<bvs_options_init_fn>(handle_, "bvs_options_init", library_, wp);
  api_->create = symbol<bvs_create_fn>(handle_, "bvs_create", library_, wp);
  api_->destroy = symbol<bvs_destroy_fn>(handle_, "bvs_destroy", library_, wp);
  api_->evaluate = symbol<bvs_evaluate_fn>(handle_, "bvs_evaluate", library_, wp);
  api_->last_error = symbol<bvs_last_error_fn>(handle_, "bvs_last_error", library_, wp);
  api_->get_info = symbol<bvs_get_info_fn>(handle_, "bvs_get_info", library_, wp);
  api_->status_text = symbol<bvs_status_text_fn>(handle_, "bvs_status_text", library_, wp);

  bvs_options opt;
  api_->options_init(&opt);
  opt.interpolation = BVS_INTERP_CUBIC;  // C1: the BDF Newton iteration sees a continuous Jacobian
  opt.range_policy = BVS_RANGE_QUIET;    // the flags say it; the host reports them in the results
  if (mesh.ratio) opt.ratio = *mesh.ratio;
  const std::string diagram = mesh.diagram.string();
  const int32_t st = api_->create(diagram.c_str(), &opt, &instance_);
  if (st != BVS_OK) {
    std::string why = instance_ ? api_->last_error(instance_) : api_->status_text(st);
    if (instance_) api_->destroy(&instance_);
    if (st == BVS_ERR_MISMATCH)
      throw InputError(mesh.where_ratio, "mesh.ratio", units::format_number(mesh.ratio.value_or(0.0)),
                       "ratio mismatch between scenario and diagram: " + why);
    throw InputError(mesh.where_diagram, "mesh.diagram", diagram, "cannot use the diagram file: " + why);
  }
  bvs_info info;
  std::memset(&info, 0, sizeof info);
  info.size = sizeof info;
  api_->get_info(instance_, &info);
  z1_ = info.teeth_pinion;
  z2_ = info.teeth_gear;
  ratio_ = info.ratio;
  shaft_angle_ = info.shaft_angle;
  sin_shaft_ = std::sin(shaft_angle_);
  cos_shaft_ = std::cos(shaft_angle_);
  te_max_ = info.te_loaded_max;

  // The drive senses of the two rotation axes come from the file (bvs_info's rotation axes: the
  // pinion's turns with α about the common perpendicular, so only its sign along the nominal axis
  // line (0, sin Σ, cos Σ) is kept). One evaluation in drive-flank contact checks them: there the
  // mesh must drive the gear forward (τG > 0) and brake the pinion (τP < 0).
  axis_gear_ = {0.0, 0.0, 1.0};
  const std::array<double, 3> pinion_line = {0.0, std::sin(shaft_angle_), std::cos(shaft_angle_)};
  sign_gear_ = info.gear_rotation_axis[2] < 0 ? -1.0 : 1.0;
  sign_pinion_ = dot(pinion_line, info.pinion_rotation_axis) < 0 ? -1.0 : 1.0;
  const std::array<double, 4> nominal{};
  const Torques free = evaluate(0.0, 0.0, 0.0, 0.0, nominal, false);
  const Torques probe = evaluate(0.0, -(free.te_load_free + 0.5 * te_max_), 0.0, 0.0, nominal, false);
  if (probe.contact != BVS_CONTACT_DRIVE || !(probe.gear > 0.0) || !(probe.pinion < 0.0))
    throw InputError(mesh.where_diagram, "mesh.diagram", diagram,
                     "in drive-flank contact the diagram's forces do not drive the gear forward and brake the pinion "
                     "about the file's rotation axes (pinion_rotation_axis, gear_rotation_axis)");
}

MeshPlugin::~MeshPlugin() {
  if (instance_) api_->destroy(&instance_);
  if (handle_) dlclose(handle_);
}

MeshPlugin::Torques MeshPlugin::evaluate(double phi_p, double phi_g, double omega_p, double omega_g,
                                         const std::array<double, 4>& pose, bool with_jacobian) const {
  bvs_input in;
  std::memset(&in, 0, sizeof in);
  in.size = sizeof in;
  in.x[BVS_X_PHI_PINION] = phi_p;
  in.x[BVS_X_PHI_GEAR] = phi_g;
  in.x[BVS_X_OMEGA_PINION] = omega_p;
  in.x[BVS_X_OMEGA_GEAR] = omega_g;
  for (int k = 0; k < 4; ++k) in.x[BVS_X_V + k] = pose[static_cast<std::size_t>(k)];
  bvs_output out;
  std::memset(&out, 0, sizeof out);
  out.size = sizeof out;
  double jac[BVS_NY * BVS_NX];
  const int32_t st = api_->evaluate(instance_, &in, &out, with_jacobian ? jac : nullptr, BVS_NY * BVS_NX);
  if (st < 0)
    throw NumericalError("mesh-force plugin " + library_ + ": " + api_->last_error(instance_) + " (at φP = " +
                         units::format_number(phi_p) + " rad, φG = " + units::format_number(phi_g) +
                         " rad, ωP = " + units::format_number(omega_p) + " rad/s)");
  // the pinion axis turns with the shaft-angle change α (usually zero: then Σ's sine and cosine)
  const double s = shaft_angle_ + pose[3];
  const double sin_s = pose[3] == 0.0 ? sin_shaft_ : std::sin(s), cos_s = pose[3] == 0.0 ? cos_shaft_ : std::cos(s);
  const std::array<double, 3> ep = {0.0, sin_s, cos_s};
  Torques t;
  t.status = st;
  t.contact = out.contact;
  t.flags = out.flags;
  t.pinion = sign_pinion_ * dot(ep, &out.y[BVS_Y_MOMENT_PINION]);
  t.gear = sign_gear_ * dot(axis_gear_, &out.y[BVS_Y_MOMENT_GEAR]);
  t.te_total = out.y[BVS_Y_TE_TOTAL];
  t.te_load_free = out.y[BVS_Y_TE_LOAD_FREE];
  t.te_loaded = out.y[BVS_Y_TE_LOADED];
  t.te_rate = out.y[BVS_Y_TE_RATE];
  for (int k = 0; k < 6; ++k) t.wrench_gear[static_cast<std::size_t>(k)] = out.y[BVS_Y_FORCE_GEAR + k];
  // generalised pose forces: V moves the pinion along +x, H along its axis ep, G the gear along +z,
  // α turns the pinion axis about −x (de_p/dα = −x × e_p) around O_P
  const double* y = out.y;
  const std::array<double, 3> dep = {0.0, cos_s, -sin_s};  // d(ep)/dα
  t.pose_force = {y[BVS_Y_FORCE_PINION + 0], dot(ep, &y[BVS_Y_FORCE_PINION]), y[BVS_Y_FORCE_GEAR + 2],
                  -y[BVS_Y_MOMENT_PINION + 0]};
  if (with_jacobian) {
    for (int j = 0; j < BVS_NX; ++j) {
      double dp[3], dg[3], dF[3];
      for (int c = 0; c < 3; ++c) {
        dp[c] = jac[(BVS_Y_MOMENT_PINION + c) * BVS_NX + j];
        dg[c] = jac[(BVS_Y_MOMENT_GEAR + c) * BVS_NX + j];
        dF[c] = jac[(BVS_Y_FORCE_PINION + c) * BVS_NX + j];
      }
      const auto J = static_cast<std::size_t>(j);
      t.d[0][J] = sign_pinion_ * dot(ep, dp);
      t.d[1][J] = sign_gear_ * dot(axis_gear_, dg);
      t.d_pose_force[0][J] = dF[0];
      t.d_pose_force[1][J] = dot(ep, dF);
      t.d_pose_force[2][J] = jac[(BVS_Y_FORCE_GEAR + 2) * BVS_NX + j];
      t.d_pose_force[3][J] = -dp[0];
    }
    // the axes turn with α
    t.d[0][BVS_X_ALPHA] += sign_pinion_ * dot(dep, &y[BVS_Y_MOMENT_PINION]);
    t.d_pose_force[1][BVS_X_ALPHA] += dot(dep, &y[BVS_Y_FORCE_PINION]);
  }
  return t;
}

}  // namespace bevelsim::mbs
