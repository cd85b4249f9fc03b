#include "stiff/cvode_solver.h"
#include "stiff/second_order_solver.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <string>

namespace rotordem::stiff {

namespace {

class CvodeSolver final : public core::StiffSolver {
 public:
  CvodeSolver(core::FirstOrderSystem& system, const core::StiffOptions& options)
      : sys_(system), opt_(options), n_(system.size()) {
    ok_ = SUNContext_Create(nullptr, &ctx_) == 0;
    if (!ok_) {
      error_ = "SUNContext_Create failed";
      return;
    }
    y_ = N_VNew_Serial(n_, ctx_);
    dky_ = N_VNew_Serial(n_, ctx_);
    atol_ = N_VNew_Serial(n_, ctx_);
    if (!opt_.tangent_atol.empty()) {
      w_ = N_VNew_Serial(n_, ctx_);
      watol_ = N_VNew_Serial(n_, ctx_);
      if (w_ == nullptr || watol_ == nullptr) {
        ok_ = false;
        error_ = "SUNDIALS allocation failed";
        return;
      }
      for (int i = 0; i < n_; ++i) {
        NV_Ith_S(watol_, i) = i < static_cast<int>(opt_.tangent_atol.size())
                                  ? opt_.tangent_atol[i]
                                  : opt_.tangent_atol.back();
      }
    }
    blocks_ = opt_.analytic_jacobian;
    mat_ = blocks_ ? make_second_order_matrix(n_ / 2, ctx_) : SUNDenseMatrix(n_, n_, ctx_);
    if (y_ == nullptr || dky_ == nullptr || atol_ == nullptr || mat_ == nullptr) {
      ok_ = false;
      error_ = "SUNDIALS allocation failed";
      return;
    }
    // With the core's Jacobian the matrices are second-order block matrices and the Newton
    // matrix I - gamma J is solved through its n x n velocity Schur complement
    // (stiff/second_order_solver.h); the solver's own difference quotients need the dense ones.
    ls_ = blocks_ ? make_second_order_linear_solver(n_ / 2, ctx_)
                  : SUNLinSol_Dense(y_, mat_, ctx_);
    mem_ = CVodeCreate(CV_BDF, ctx_);
    ok_ = ls_ != nullptr && mem_ != nullptr;
    if (!ok_) error_ = "CVodeCreate failed";
    for (int i = 0; i < n_; ++i) {
      NV_Ith_S(atol_, i) = i < static_cast<int>(opt_.atol.size()) ? opt_.atol[i] : 1e-10;
    }
  }

  ~CvodeSolver() override {
    if (mem_ != nullptr) CVodeFree(&mem_);
    if (ls_ != nullptr) SUNLinSolFree(ls_);
    if (mat_ != nullptr) SUNMatDestroy(mat_);
    if (watol_ != nullptr) N_VDestroy(watol_);
    if (w_ != nullptr) N_VDestroy(w_);
    if (atol_ != nullptr) N_VDestroy(atol_);
    if (dky_ != nullptr) N_VDestroy(dky_);
    if (y_ != nullptr) N_VDestroy(y_);
    if (ctx_ != nullptr) SUNContext_Free(&ctx_);
  }

  bool reset(double t0, const double* y0) override {
    if (!ok_) return false;
    std::copy(y0, y0 + n_, N_VGetArrayPointer(y_));
    int flag = 0;
    if (!initialised_) {
      flag = CVodeInit(mem_, &CvodeSolver::rhs, t0, y_);
      if (flag == CV_SUCCESS) flag = CVodeSetUserData(mem_, this);
      if (flag == CV_SUCCESS) flag = CVodeSetErrHandlerFn(mem_, &CvodeSolver::on_error, this);
      if (flag == CV_SUCCESS) flag = CVodeSVtolerances(mem_, opt_.rtol, atol_);
      if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(mem_, ls_, mat_);
      if (flag == CV_SUCCESS && opt_.analytic_jacobian) {
        flag = CVodeSetJacFn(mem_, &CvodeSolver::jacobian);
      }
      if (flag == CV_SUCCESS) flag = CVodeSetMaxOrd(mem_, std::clamp(opt_.max_order, 1, 5));
      if (flag == CV_SUCCESS && opt_.h_max > 0.0) flag = CVodeSetMaxStep(mem_, opt_.h_max);
      if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(mem_, -1);  // one step per call
      if (flag == CV_SUCCESS && sys_.num_roots() > 0) {
        flag = CVodeRootInit(mem_, sys_.num_roots(), &CvodeSolver::roots);
      }
      initialised_ = flag == CV_SUCCESS;
    } else {
      flag = CVodeReInit(mem_, t0, y_);
    }
    if (flag == CV_SUCCESS && opt_.h_init > 0.0) flag = CVodeSetInitStep(mem_, opt_.h_init);
    t_last_ = t_start_ = t0;
    tstop_ = -1.0;
    return flag == CV_SUCCESS;
  }

  core::StiffStepStatus step(double t_stop, double* t, double* y) override {
    if (t_stop != tstop_) {
      if (CVodeSetStopTime(mem_, t_stop) != CV_SUCCESS) return core::StiffStepStatus::failure;
      tstop_ = t_stop;
    }
    t_start_ = t_last_;
    double t_out = t_last_;
    const int flag = CVode(mem_, t_stop, y_, &t_out, CV_ONE_STEP);
    if (flag < 0) return core::StiffStepStatus::failure;
    if (flag == CV_TSTOP_RETURN) tstop_ = -1.0;  // tstop is cleared once reached
    t_last_ = t_out;
    ++steps_;
    *t = t_out;
    std::copy(N_VGetArrayPointer(y_), N_VGetArrayPointer(y_) + n_, y);
    return flag == CV_ROOT_RETURN ? core::StiffStepStatus::root : core::StiffStepStatus::ok;
  }

  bool dense(double t, double* y) override {
    if (CVodeGetDky(mem_, t, 0, dky_) != CV_SUCCESS) return false;
    std::copy(N_VGetArrayPointer(dky_), N_VGetArrayPointer(dky_) + n_, y);
    return true;
  }

  double last_step_start() const override { return t_start_; }

  // CVODES forward sensitivity with one direction and a user right-hand side (no parameters):
  // the tangent's equation is linear, w' = J(t, y) w, with the state's steps; staggered
  // corrector (the state's Newton iteration converges first, then the tangent's with the same
  // Newton matrix), the tangent in the error test.
  bool reset_tangent(const double* w0) override {
    if (!ok_ || !initialised_ || w_ == nullptr) return false;
    std::copy(w0, w0 + n_, N_VGetArrayPointer(w_));
    int flag = 0;
    if (!tangent_initialised_) {
      flag = CVodeSensInit1(mem_, 1, CV_STAGGERED, &CvodeSolver::tangent_rhs, &w_);
      if (flag == CV_SUCCESS) flag = CVodeSensSVtolerances(mem_, opt_.tangent_rtol, &watol_);
      if (flag == CV_SUCCESS) flag = CVodeSetSensErrCon(mem_, SUNTRUE);
      tangent_initialised_ = flag == CV_SUCCESS;
    } else {
      flag = CVodeSensReInit(mem_, CV_STAGGERED, &w_);
    }
    return flag == CV_SUCCESS;
  }

  bool tangent(double* w) override {
    if (!tangent_initialised_) return false;
    double t = 0.0;
    if (CVodeGetSens(mem_, &t, &w_) != CV_SUCCESS) return false;
    std::copy(N_VGetArrayPointer(w_), N_VGetArrayPointer(w_) + n_, w);
    return true;
  }

  std::int64_t steps() const override { return steps_; }
  std::int64_t jacobian_updates() const override { return sys_.jacobian_evaluations; }
  std::string last_error() const override { return error_; }

 private:
  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<CvodeSolver*>(data);
    // > 0: recoverable (CVODE retries with a smaller step).
    return self->sys_.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
  }
  static int jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix jac, void* data,
                      N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<CvodeSolver*>(data);
    second_order_set_upper(jac, 0.0, 1.0);  // dq'/dq = 0, dq'/dv = I
    return self->sys_.jacobian_blocks(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy),
                                      second_order_block_a(jac), second_order_block_b(jac))
               ? 0
               : 1;
  }
  static int tangent_rhs(int, sunrealtype t, N_Vector y, N_Vector ydot, int, N_Vector w,
                         N_Vector wdot, void* data, N_Vector, N_Vector) {
    auto* self = static_cast<CvodeSolver*>(data);
    return self->sys_.tangent_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot),
                                  N_VGetArrayPointer(w), N_VGetArrayPointer(wdot))
               ? 0
               : 1;
  }
  static int roots(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
    static_cast<CvodeSolver*>(data)->sys_.roots(t, N_VGetArrayPointer(y), g);
    return 0;
  }
  static void on_error(int code, const char* module, const char* function, char* msg,
                       void* data) {
    auto* self = static_cast<CvodeSolver*>(data);
    if (code < 0) {  // warnings (code > 0) are not errors
      self->error_ = std::string(module) + "/" + function + ": " + msg;
    }
  }

  core::FirstOrderSystem& sys_;
  core::StiffOptions opt_;
  int n_ = 0;
  bool ok_ = false, initialised_ = false, tangent_initialised_ = false;
  bool blocks_ = true;  // second-order block matrices (else dense, for CVODE's own DQ)
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr, dky_ = nullptr, atol_ = nullptr;
  N_Vector w_ = nullptr, watol_ = nullptr;  // the tangent and its tolerances (reset_tangent)
  SUNMatrix mat_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  void* mem_ = nullptr;
  double t_last_ = 0.0, t_start_ = 0.0, tstop_ = -1.0;
  std::int64_t steps_ = 0;
  std::string error_;
};

std::unique_ptr<core::StiffSolver> make(core::FirstOrderSystem& system,
                                        const core::StiffOptions& options) {
  return std::make_unique<CvodeSolver>(system, options);
}

}  // namespace

std::unique_ptr<core::StiffSolver> make_cvode_solver(core::FirstOrderSystem& system,
                                                     const core::StiffOptions& options) {
  return make(system, options);
}

void register_cvode() {
  core::set_stiff_solver_factory(&make, "SUNDIALS CVODES " SUNDIALS_VERSION);
}

}  // namespace rotordem::stiff
