// The SUNDIALS adapter: the one translation unit of bevelsim that includes SUNDIALS headers
// (STYLE.md). CVODE BDF with a dense (this file's, below) or KLU linear solver, the model's analytic
// Jacobian, root finding for the backlash events, and the energy accounting as four extra states
// (below). Only plain CVODE features are used; the library linked is CVODES.
#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <sstream>
#include <utility>

#include "integrator.hpp"

#if SUNDIALS_VERSION_MAJOR < 6
#error "bevelsim needs SUNDIALS 6 or newer (Debian 12: libsundials-dev 6.4)"
#endif

namespace bevelsim::mbs {

namespace {
constexpr int kWork = 4;  // the work integrals appended to the model's state
const double kSqrtEps = std::sqrt(std::numeric_limits<double>::epsilon());

// ---- CVODE's vector, matrix and linear-solver kernels, compiled with bevelsim --------------------
// The distribution's SUNDIALS (Debian 12: libsundials 6.4.1+dfsg1) is built without optimisation
// (-O0): its serial vector kernels, the dense LU and the dense matrix copies executed 70 % of the
// instructions of a bench_mbs run, for vectors of 14 entries (callgrind). SUNDIALS dispatches every
// such operation through the object's table of operations, which is per object: CVODE clones its
// work vectors from the state vector given to CVodeInit (N_VClone copies the table) and its saved
// Jacobian from the matrix (SUNMatClone, below), so the kernels set on those two objects are the ones
// CVODE runs. The same arithmetic, element by element; aliasing of the output with an input, which
// SUNDIALS allows, is safe because each element is read before it is written.
namespace kernels {

inline double* data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype length(N_Vector v) { return NV_LENGTH_S(v); }

void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  const sunindextype n = length(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(sunrealtype c, N_Vector z) { std::fill_n(data(z), length(z), c); }
void prod(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}
void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = c * xd[i];
}
void abs(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]);
}
void inv(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}
void add_const(N_Vector x, sunrealtype b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] + b;
}
sunrealtype dot(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  double s = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) s += xd[i] * yd[i];
  return s;
}
sunrealtype max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}
sunrealtype wsqr_sum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  double s = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    const double p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}
sunrealtype wsqr_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const double *xd = data(x), *wd = data(w), *idd = data(id);
  double s = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i)
    if (idd[i] > 0.0) {
      const double p = xd[i] * wd[i];
      s += p * p;
    }
  return s;
}
sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqr_sum(x, w) / static_cast<double>(length(x)));
}
sunrealtype wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(wsqr_sum_mask(x, w, id) / static_cast<double>(length(x)));
}
sunrealtype wl2_norm(N_Vector x, N_Vector w) { return std::sqrt(wsqr_sum(x, w)); }
sunrealtype l1_norm(N_Vector x) {
  const double* xd = data(x);
  double s = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) s += std::abs(xd[i]);
  return s;
}
sunrealtype min(N_Vector x) {
  const double* xd = data(x);
  double m = xd[0];
  for (sunindextype i = 1, n = length(x); i < n; ++i) m = std::min(m, xd[i]);
  return m;
}
void compare(sunrealtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}
sunbooleantype inv_test(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  sunbooleantype ok = SUNTRUE;
  for (sunindextype i = 0, n = length(z); i < n; ++i) {
    if (xd[i] == 0.0) ok = SUNFALSE;
    else zd[i] = 1.0 / xd[i];
  }
  return ok;
}
// z = Σ c_j X_j (z may be X_0)
int linear_combination(int nv, sunrealtype* c, N_Vector* X, N_Vector z) {
  if (nv < 1) return -1;
  constexpr int kMax = 16;  // CVODE's combinations: at most q + 1 <= 6 vectors (Nordsieck array)
  if (nv > kMax) {
    N_VScale(c[0], X[0], z);  // generic: z may be X_0 only
    for (int j = 1; j < nv; ++j) N_VLinearSum(c[j], X[j], 1.0, z, z);
    return 0;
  }
  const double* x[kMax];
  for (int j = 0; j < nv; ++j) x[j] = data(X[j]);
  double* zd = data(z);
  const sunindextype n = length(z);
  for (sunindextype i = 0; i < n; ++i) {
    double s = c[0] * x[0][i];
    for (int j = 1; j < nv; ++j) s += c[j] * x[j][i];
    zd[i] = s;
  }
  return 0;
}
// Z_j = a_j x + Y_j (Z_j may be Y_j)
int scale_add_multi(int nv, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nv < 1) return -1;
  const double* xd = data(x);
  const sunindextype n = length(x);
  for (int j = 0; j < nv; ++j) {
    const double* yd = data(Y[j]);
    double* zd = data(Z[j]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[j] * xd[i] + yd[i];
  }
  return 0;
}

void install(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvdotprod = dot;
  o->nvmaxnorm = max_norm;
  o->nvwrmsnorm = wrms_norm;
  o->nvwrmsnormmask = wrms_norm_mask;
  o->nvmin = min;
  o->nvwl2norm = wl2_norm;
  o->nvl1norm = l1_norm;
  o->nvcompare = compare;
  o->nvinvtest = inv_test;
  o->nvlinearcombination = linear_combination;
  o->nvscaleaddmulti = scale_add_multi;
  o->nvdotprodlocal = dot;
  o->nvmaxnormlocal = max_norm;
  o->nvminlocal = min;
  o->nvl1normlocal = l1_norm;
  o->nvinvtestlocal = inv_test;
  o->nvwsqrsumlocal = wsqr_sum;
  o->nvwsqrsummasklocal = wsqr_sum_mask;
}

// The dense matrix: CVODE's Newton matrix I − γJ is formed from the saved Jacobian each setup.
int mat_zero(SUNMatrix A) {
  std::fill_n(SM_DATA_D(A), SM_LDATA_D(A), 0.0);
  return 0;
}
int mat_copy(SUNMatrix A, SUNMatrix B) {  // B = A
  if (SM_LDATA_D(A) != SM_LDATA_D(B)) return -1;
  std::copy_n(SM_DATA_D(A), SM_LDATA_D(A), SM_DATA_D(B));
  return 0;
}
int mat_scale_add_identity(sunrealtype c, SUNMatrix A) {  // A = c A + I
  double* a = SM_DATA_D(A);
  const sunindextype m = SM_ROWS_D(A), n = SM_COLUMNS_D(A);
  for (sunindextype k = 0; k < m * n; ++k) a[k] *= c;
  for (sunindextype k = 0; k < std::min(m, n); ++k) a[k + k * m] += 1.0;
  return 0;
}
void install(SUNMatrix A);
SUNMatrix mat_clone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
  if (B) install(B);
  return B;
}
void install(SUNMatrix A) {
  A->ops->zero = mat_zero;
  A->ops->copy = mat_copy;
  A->ops->scaleaddi = mat_scale_add_identity;
  A->ops->clone = mat_clone;
}

// The dense linear solver. The work integrals W do not enter the right-hand side, so the Newton
// matrix is block lower triangular, [A, 0; C, I] with A = I − γJ_yy and C = −γ ∂P/∂y: only A needs
// factorising (LU with partial pivoting, as SUNDIALS' dense solver), and W's part of the solution
// follows by substitution, x_W = b_W − C x_y. The solves (one per Newton iteration, ten or more per
// factorisation) then multiply by K = [A⁻¹; −C A⁻¹], formed once per setup from the LU: a dense
// product of 14 × 10 entries costs a fraction of the triangular solves with their short inner loops.
// The Newton iteration needs no more accuracy than that (it converges with Jacobians several steps
// old). A matrix without the block structure (never from this adapter) is inverted whole.
struct BlockLU {
  int n = 0;  // the leading block
  int m = 0;  // the order inverted at the last setup: n, or N without the structure
  int N = 0;
  std::vector<double> lu;  // m × m, column-major
  std::vector<int> piv;
  std::vector<double> K;    // N × m, row-major
  std::vector<double> rhs;  // scratch: b_y
  sunindextype last_flag = 0;
};
BlockLU& content(SUNLinearSolver S) { return *static_cast<BlockLU*>(S->content); }

SUNLinearSolver_Type ls_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID ls_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
sunindextype ls_last_flag(SUNLinearSolver S) { return content(S).last_flag; }
int ls_setup(SUNLinearSolver S, SUNMatrix A) {
  BlockLU& f = content(S);
  const int N = static_cast<int>(SM_ROWS_D(A));
  if (N != f.N || SM_COLUMNS_D(A) != N) return SUNLS_ILL_INPUT;
  const double* a = SM_DATA_D(A);
  bool block = true;
  for (int c = f.n; c < N && block; ++c)
    for (int r = 0; r < N; ++r)
      if (a[r + c * N] != (r == c ? 1.0 : 0.0)) {
        block = false;
        break;
      }
  const int m = block ? f.n : N;
  const auto mm = static_cast<std::size_t>(m);
  f.m = m;
  f.lu.resize(mm * mm);
  f.piv.resize(mm);
  f.rhs.resize(mm);
  f.K.assign(static_cast<std::size_t>(N) * mm, 0.0);
  for (int c = 0; c < m; ++c) std::copy_n(a + c * N, m, f.lu.data() + c * m);
  // LU with partial pivoting, column by column, whole rows swapped (as LAPACK's dgetf2)
  double* lu = f.lu.data();
  for (int k = 0; k < m; ++k) {
    int p = k;
    double big = std::abs(lu[k + k * m]);
    for (int r = k + 1; r < m; ++r)
      if (std::abs(lu[r + k * m]) > big) {
        big = std::abs(lu[r + k * m]);
        p = r;
      }
    f.piv[static_cast<std::size_t>(k)] = p;
    if (big == 0.0) {
      f.last_flag = k + 1;
      return SUNLS_LUFACT_FAIL;
    }
    if (p != k)
      for (int c = 0; c < m; ++c) std::swap(lu[k + c * m], lu[p + c * m]);
    const double inv = 1.0 / lu[k + k * m];
    for (int r = k + 1; r < m; ++r) lu[r + k * m] *= inv;
    for (int c = k + 1; c < m; ++c) {
      const double u = lu[k + c * m];
      if (u != 0.0)
        for (int r = k + 1; r < m; ++r) lu[r + c * m] -= lu[r + k * m] * u;
    }
  }
  // A⁻¹ column by column: P, L (unit diagonal), U applied to the unit vectors
  std::vector<double>& e = f.rhs;
  for (int j = 0; j < m; ++j) {
    std::fill(e.begin(), e.end(), 0.0);
    e[static_cast<std::size_t>(j)] = 1.0;
    for (int k = 0; k < m; ++k) {
      const int p = f.piv[static_cast<std::size_t>(k)];
      if (p != k) std::swap(e[static_cast<std::size_t>(k)], e[static_cast<std::size_t>(p)]);
    }
    double* v = e.data();
    for (int k = 0; k < m; ++k) {  // v is zero above the permuted unit entry
      const double vk = v[k];
      if (vk != 0.0)
        for (int r = k + 1; r < m; ++r) v[r] -= lu[r + k * m] * vk;
    }
    for (int k = m - 1; k >= 0; --k) {
      const double vk = v[k] /= lu[k + k * m];
      for (int r = 0; r < k; ++r) v[r] -= lu[r + k * m] * vk;
    }
    for (int r = 0; r < m; ++r) f.K[static_cast<std::size_t>(r) * mm + static_cast<std::size_t>(j)] = e[static_cast<std::size_t>(r)];
  }
  // W's rows: −C A⁻¹
  for (int r = m; r < N; ++r) {
    double* kr = f.K.data() + static_cast<std::size_t>(r) * mm;
    for (int c = 0; c < m; ++c) {
      const double cv = a[r + c * N];
      if (cv == 0.0) continue;
      const double* ki = f.K.data() + static_cast<std::size_t>(c) * mm;  // row c of A⁻¹
      for (int j = 0; j < m; ++j) kr[j] -= cv * ki[j];
    }
  }
  f.last_flag = 0;
  return SUNLS_SUCCESS;
}
int ls_solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  BlockLU& f = content(S);
  if (f.m == 0) return SUNLS_ILL_INPUT;  // no setup yet
  const int m = f.m, N = f.N;
  const auto mm = static_cast<std::size_t>(m);
  double* xd = data(x);
  double* by = f.rhs.data();
  std::copy_n(data(b), m, by);  // x may be b
  const double* bw = data(b) + m;
  for (int r = 0; r < N; ++r) {
    const double* kr = f.K.data() + static_cast<std::size_t>(r) * mm;
    double s = 0.0;
    for (std::size_t c = 0; c < mm; ++c) s += kr[c] * by[c];
    xd[r] = r < m ? s : bw[r - m] + s;
  }
  return SUNLS_SUCCESS;
}
int ls_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  delete static_cast<BlockLU*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}
SUNLinearSolver block_lu(int n, int N, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = ls_type;
  S->ops->getid = ls_id;
  S->ops->setup = ls_setup;
  S->ops->solve = ls_solve;
  S->ops->lastflag = ls_last_flag;
  S->ops->free = ls_free;
  auto* f = new BlockLU;
  f->n = n;
  f->N = N;
  S->content = f;
  return S;
}

}  // namespace kernels
}  // namespace

struct Integrator::Impl {
  const Model* model = nullptr;
  SUNContext ctx = nullptr;
  int n = 0;  // the model's states; CVODE integrates n + kWork (the work integrals appended)
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  std::vector<double> model_jac, dense, perturbed;  // scratch for the Jacobian
  double rtol = 0.0;
  std::vector<double> atol, weight_scale;  // per state of CVODE's vector (see error_weights)
  std::string last_message;
  std::exception_ptr pending;  // an exception thrown inside a callback, rethrown after CVode()
  long steps_offset = 0, rhs_offset = 0, jac_offset = 0;  // counters survive CVodeReInit

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  // The work integrals W (input, output, dissipated, mesh; J) ride at the end of CVODE's state:
  // W' = Model::powers(t, y), which Model::at computed and cached with the right-hand side at the
  // same (t, y), so they cost no model evaluation. (As CVODES quadratures they cost one each step:
  // the quadrature is evaluated at the corrected state, where the right-hand side never was.)
  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    try {
      const double* yy = NV_DATA_S(y);
      double* yd = NV_DATA_S(ydot);
      const int flag = self->model->rhs(t, yy, yd);
      const auto p = self->model->powers(t, yy);
      std::memcpy(yd + self->n, p.data(), sizeof(double) * kWork);
      return flag;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  // The error weights: CVODE's 1 / (rtol |y_i| + atol_i), scaled so that the weighted RMS norm of
  // the n + 4 vector is sqrt(‖e_model‖² + ‖e_W‖²), each norm taken as if alone (over n and over 4
  // entries). The model's part of the error test and of the Newton convergence test is then the
  // one it had without W (a plain RMS over n + 4 entries would loosen it by sqrt((n + 4) / n)),
  // and W is held to its tolerances like a CVODES quadrature with error control: there the error
  // norm is the larger of the two, here at most sqrt(2) times that. (W's atol, IntegratorOptions::
  // work_atol, must not be too tight: the mesh work swings about zero, so near its zeros atol alone
  // holds it, and 1e-9 J set the step, simulator.cpp.)
  static int error_weights(N_Vector y, N_Vector ewt, void* data) {
    auto* self = static_cast<Impl*>(data);
    const double* yy = NV_DATA_S(y);
    double* w = NV_DATA_S(ewt);
    const std::size_t N = self->atol.size();
    for (std::size_t i = 0; i < N; ++i) {
      const double tol = self->rtol * std::abs(yy[i]) + self->atol[i];
      if (!(tol > 0.0)) return -1;  // as CVodeSVtolerances: a zero atol on a zero state
      w[i] = self->weight_scale[i] / tol;
    }
    return 0;
  }
  // The Jacobian of the n + 4 states, column-major into `dense` (N × N): the model's n × n block,
  // W's columns zero (the model does not depend on W) and W's rows ∂P/∂y by forward differences,
  // one model evaluation per model state. W does not feed back into the model, so the rows change
  // nothing in the model's Newton iterates; but with W's rows zero, each iteration would update W
  // with P at the model's previous iterate, leaving W a Newton error γ (∂P/∂y) δy behind. With W's
  // tolerance at 1e-9 J (the mesh work swings about zero) that error made the Newton convergence
  // and the error tests fail and cut the step (bench_mbs at rtol 1e-6: 45 % more steps than the
  // quadratures took, 70 % more right-hand sides). The
  // difference quotients cost n model evaluations per Jacobian (one in about 60 steps), the
  // quadratures cost one each step (at the corrected state, where the right-hand side never was).
  void jacobian(double t, const double* y) {
    const std::size_t n = static_cast<std::size_t>(this->n), N = n + kWork;
    model_jac.resize(n * n);
    model->jacobian(t, y, model_jac.data());
    dense.assign(N * N, 0.0);
    for (std::size_t c = 0; c < n; ++c) std::copy_n(model_jac.data() + c * n, n, dense.data() + c * N);
    const std::array<double, 4> p0 = model->powers(t, y);  // the right-hand side's point: cached
    perturbed.assign(y, y + n);
    for (std::size_t j = 0; j < n; ++j) {
      // a step of one tolerance unit, the size of the Newton corrections these rows act on
      const double inc = std::max(kSqrtEps * std::abs(y[j]), rtol * std::abs(y[j]) + atol[j]);
      perturbed[j] = y[j] + inc;
      const double h = perturbed[j] - y[j];  // the step as represented
      const std::array<double, 4> p = model->powers(t, perturbed.data());
      for (std::size_t k = 0; k < kWork; ++k) dense[n + k + j * N] = (p[k] - p0[k]) / h;
      perturbed[j] = y[j];
    }
  }
  static int jac_dense(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    try {
      // SUNDIALS dense matrices are column-major with the leading dimension N, like `dense`
      self->jacobian(t, NV_DATA_S(y));
      std::copy(self->dense.begin(), self->dense.end(), SUNDenseMatrix_Data(J));
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static int jac_sparse(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    try {
      self->jacobian(t, NV_DATA_S(y));
      const int n = self->n, N = n + kWork;
      // column-compressed: the model's block where nonzero (the models are small; KLU exploits the
      // sparsity), W's rows in full (a fixed pattern, whatever the differences give) and the
      // diagonal always (the Newton matrix I − γJ has it)
      sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
      sunindextype* rowidx = SUNSparseMatrix_IndexValues(J);
      double* val = SUNSparseMatrix_Data(J);
      sunindextype nz = 0;
      for (int c = 0; c < N; ++c) {
        colptr[c] = nz;
        for (int r = 0; r < N; ++r) {
          const double v = self->dense[static_cast<std::size_t>(r + c * N)];
          if (v != 0.0 || r == c || (r >= n && c < n)) {
            rowidx[nz] = r;
            val[nz] = v;
            ++nz;
          }
        }
      }
      colptr[N] = nz;
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static int roots(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
    auto* self = static_cast<Impl*>(data);
    try {
      self->model->roots(t, NV_DATA_S(y), g);
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static void on_error(int, const char* module, const char* function, char* msg, void* data) {
    static_cast<Impl*>(data)->last_message = std::string(module) + "/" + function + ": " + msg;
  }
  void check(int flag, const char* what) const {
    if (flag < 0) throw NumericalError(std::string("mbs: SUNDIALS ") + what + " failed (" + std::to_string(flag) + ")");
  }
};

Integrator::Integrator(const Model& model, const std::vector<double>& y0, double t0, const IntegratorOptions& o)
    : impl_(std::make_unique<Impl>()), t_(t0), y_(y0) {
  Impl& m = *impl_;
  m.model = &model;
  m.n = model.n();
  if (static_cast<int>(y0.size()) != m.n) throw NumericalError("mbs: the initial state has the wrong size");
  const sunindextype N = m.n + kWork;
  m.check(SUNContext_Create(NULL, &m.ctx), "SUNContext_Create");
  m.y = N_VNew_Serial(N, m.ctx);
  if (!m.y) throw NumericalError("mbs: cannot create the state vector");
  kernels::install(m.y);  // before CVodeInit, which clones it
  double* yy = NV_DATA_S(m.y);
  std::copy(y0.begin(), y0.end(), yy);
  std::fill(yy + m.n, yy + N, 0.0);  // W(t0) = 0
  m.mem = CVodeCreate(CV_BDF, m.ctx);
  if (!m.mem) throw NumericalError("mbs: CVodeCreate failed");
  m.check(CVodeSetErrHandlerFn(m.mem, Impl::on_error, &m), "CVodeSetErrHandlerFn");
  m.check(CVodeInit(m.mem, Impl::rhs, t0, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData");
  m.rtol = o.rtol;
  m.atol.resize(static_cast<std::size_t>(N));
  m.weight_scale.resize(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    m.atol[i] = k >= m.n ? o.work_atol : model.is_rate(k) ? o.atol * o.rate_scale : o.atol;
    m.weight_scale[i] = std::sqrt(static_cast<double>(N) / (k >= m.n ? kWork : m.n));
  }
  m.check(CVodeWFtolerances(m.mem, Impl::error_weights), "CVodeWFtolerances");
  m.check(CVodeSetMaxNumSteps(m.mem, 50000000), "CVodeSetMaxNumSteps");
  if (o.max_step > 0) m.check(CVodeSetMaxStep(m.mem, o.max_step), "CVodeSetMaxStep");
  if (o.sparse) {
    m.A = SUNSparseMatrix(N, N, N * N, CSC_MAT, m.ctx);
    m.LS = SUNLinSol_KLU(m.y, m.A, m.ctx);
  } else {
    m.A = SUNDenseMatrix(N, N, m.ctx);
    if (m.A) kernels::install(m.A);
    m.LS = kernels::block_lu(m.n, static_cast<int>(N), m.ctx);
  }
  if (!m.A || !m.LS) throw NumericalError("mbs: cannot create the linear solver");
  m.check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver");
  // without the analytic Jacobian CVODE's difference quotients fill W's rows with ∂P/∂y as well
  // (and W's columns with zeros, the model's cache ignoring W), at four more right-hand sides
  if (o.analytic_jacobian || o.sparse)  // KLU needs a user Jacobian
    m.check(CVodeSetJacFn(m.mem, o.sparse ? Impl::jac_sparse : Impl::jac_dense), "CVodeSetJacFn");
  if (model.nroots() > 0) m.check(CVodeRootInit(m.mem, model.nroots(), Impl::roots), "CVodeRootInit");
}

Integrator::~Integrator() = default;

void Integrator::advance_to(double tout) {
  Impl& m = *impl_;
  while (t_ < tout) {
    sunrealtype t = t_;
    const int flag = CVode(m.mem, tout, m.y, &t, CV_NORMAL);
    if (m.pending) std::rethrow_exception(std::exchange(m.pending, nullptr));
    const double* yy = NV_DATA_S(m.y);
    if (flag < 0) {
      std::ostringstream os;
      os << "mbs: CVODE failed at t = " << t << " s (flag " << flag << ": " << m.last_message << "); state:";
      for (int k = 0; k < m.n; ++k) os << ' ' << yy[k];
      os << "; " << m.model->last_mesh_state();
      throw NumericalError(os.str());
    }
    t_ = t;
    y_.assign(yy, yy + m.n);
    if (flag == CV_ROOT_RETURN && t_ < tout) {
      // a coupling entered or left its free play: restart the BDF history at the kink (W, part of
      // the state, carries over)
      m.steps_offset = steps();
      m.rhs_offset = rhs_evals();
      m.jac_offset = jac_evals();
      m.check(CVodeReInit(m.mem, t_, m.y), "CVodeReInit");
    }
  }
}

std::array<double, 4> Integrator::work() const {
  // CVode leaves the state at the time it returned, t_: W since t0
  const double* w = N_VGetArrayPointer(impl_->y) + impl_->n;
  return {w[0], w[1], w[2], w[3]};
}

std::string Integrator::statistics() const {
  long nst = 0, nfe = 0, netf = 0, nni = 0, ncfn = 0, nje = 0, nsetups = 0;
  int qlast = 0;
  sunrealtype hlast = 0, hcur = 0;
  CVodeGetNumSteps(impl_->mem, &nst);
  CVodeGetNumRhsEvals(impl_->mem, &nfe);
  CVodeGetNumErrTestFails(impl_->mem, &netf);
  CVodeGetNumNonlinSolvIters(impl_->mem, &nni);
  CVodeGetNumNonlinSolvConvFails(impl_->mem, &ncfn);
  CVodeGetNumJacEvals(impl_->mem, &nje);
  CVodeGetNumLinSolvSetups(impl_->mem, &nsetups);
  CVodeGetLastOrder(impl_->mem, &qlast);
  CVodeGetLastStep(impl_->mem, &hlast);
  CVodeGetCurrentStep(impl_->mem, &hcur);
  std::ostringstream os;
  os << "steps " << nst << ", rhs " << nfe << ", error-test failures " << netf << ", Newton iterations " << nni
     << ", Newton failures " << ncfn << ", Jacobians " << nje << ", setups " << nsetups << ", last order " << qlast
     << ", last step " << hlast << " s (since the last restart)";
  return os.str();
}

long Integrator::steps() const {
  long v = 0;
  CVodeGetNumSteps(impl_->mem, &v);
  return impl_->steps_offset + v;
}
long Integrator::rhs_evals() const {
  long v = 0;
  CVodeGetNumRhsEvals(impl_->mem, &v);
  return impl_->rhs_offset + v;
}
long Integrator::jac_evals() const {
  long v = 0;
  CVodeGetNumJacEvals(impl_->mem, &v);
  return impl_->jac_offset + v;
}

}  // namespace bevelsim::mbs
