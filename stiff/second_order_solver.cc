#include "stiff/second_order_solver.h"

#include <nvector/nvector_serial.h>

#include <cmath>
#include <new>

#include <Eigen/Dense>

namespace rotordem::stiff {

namespace {

struct Blocks {
  explicit Blocks(int n_) : n(n_), p21(Eigen::MatrixXd::Zero(n_, n_)), p22(Eigen::MatrixXd::Zero(n_, n_)) {}
  int n;
  double a11 = 0.0, a12 = 0.0;  // the upper blocks a11 I, a12 I
  Eigen::MatrixXd p21, p22;
};

Blocks& blocks(SUNMatrix m) { return *static_cast<Blocks*>(m->content); }

SUNMatrix_ID mat_id(SUNMatrix) { return SUNMATRIX_CUSTOM; }

void mat_destroy(SUNMatrix m) {
  if (m == nullptr) return;
  delete static_cast<Blocks*>(m->content);
  m->content = nullptr;
  SUNMatFreeEmpty(m);
}

SUNMatrix mat_clone(SUNMatrix m) { return make_second_order_matrix(blocks(m).n, m->sunctx); }

int mat_zero(SUNMatrix m) {
  Blocks& b = blocks(m);
  b.a11 = b.a12 = 0.0;
  b.p21.setZero();
  b.p22.setZero();
  return 0;
}

int mat_copy(SUNMatrix from, SUNMatrix to) {  // SUNMatCopy(A, B): B = A
  const Blocks& a = blocks(from);
  Blocks& b = blocks(to);
  b.a11 = a.a11;
  b.a12 = a.a12;
  b.p21 = a.p21;
  b.p22 = a.p22;
  return 0;
}

int mat_scale_add_i(double c, SUNMatrix m) {  // A = c A + I
  Blocks& b = blocks(m);
  b.a11 = c * b.a11 + 1.0;
  b.a12 *= c;
  b.p21 *= c;
  b.p22 *= c;
  b.p22.diagonal().array() += 1.0;
  return 0;
}

int mat_scale_add(double c, SUNMatrix a_m, SUNMatrix b_m) {  // A = c A + B
  Blocks& a = blocks(a_m);
  const Blocks& b = blocks(b_m);
  a.a11 = c * a.a11 + b.a11;
  a.a12 = c * a.a12 + b.a12;
  a.p21 = c * a.p21 + b.p21;
  a.p22 = c * a.p22 + b.p22;
  return 0;
}

int mat_matvec(SUNMatrix m, N_Vector x, N_Vector y) {
  const Blocks& b = blocks(m);
  const Eigen::Map<const Eigen::VectorXd> x1(N_VGetArrayPointer(x), b.n);
  const Eigen::Map<const Eigen::VectorXd> x2(N_VGetArrayPointer(x) + b.n, b.n);
  Eigen::Map<Eigen::VectorXd> y1(N_VGetArrayPointer(y), b.n);
  Eigen::Map<Eigen::VectorXd> y2(N_VGetArrayPointer(y) + b.n, b.n);
  y1 = b.a11 * x1 + b.a12 * x2;
  y2.noalias() = b.p21 * x1;
  y2.noalias() += b.p22 * x2;
  return 0;
}

struct Factor {
  explicit Factor(int n_) : n(n_), s(n_, n_), lu(n_), rhs(n_), x2(n_) {}
  int n;
  double a11 = 1.0, a12 = 0.0;
  Eigen::MatrixXd s;  // the Schur complement
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd rhs, x2;
  int last_flag = 0;
};

Factor& factor(SUNLinearSolver ls) { return *static_cast<Factor*>(ls->content); }

SUNLinearSolver_Type ls_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID ls_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int ls_initialize(SUNLinearSolver) { return SUNLS_SUCCESS; }

int ls_setup(SUNLinearSolver ls, SUNMatrix m) {
  Factor& f = factor(ls);
  const Blocks& b = blocks(m);
  f.a11 = b.a11;
  f.a12 = b.a12;
  if (f.a11 == 0.0) return f.last_flag = SUNLS_LUFACT_FAIL;
  f.s = b.p22 - (f.a12 / f.a11) * b.p21;
  f.lu.compute(f.s);
  // A zero pivot: recoverable (CVODE retries with a smaller step).
  const double pivot = f.lu.matrixLU().diagonal().cwiseAbs().minCoeff();
  f.last_flag = pivot > 0.0 && std::isfinite(pivot) ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
  return f.last_flag;
}

int ls_solve(SUNLinearSolver ls, SUNMatrix m, N_Vector x, N_Vector rhs, realtype) {
  Factor& f = factor(ls);
  const Blocks& b = blocks(m);
  const int n = f.n;
  const Eigen::Map<const Eigen::VectorXd> b1(N_VGetArrayPointer(rhs), n);
  const Eigen::Map<const Eigen::VectorXd> b2(N_VGetArrayPointer(rhs) + n, n);
  f.rhs.noalias() = b2;
  f.rhs.noalias() -= (1.0 / f.a11) * (b.p21 * b1);
  f.x2 = f.lu.solve(f.rhs);
  Eigen::Map<Eigen::VectorXd> x1(N_VGetArrayPointer(x), n);
  Eigen::Map<Eigen::VectorXd> xv(N_VGetArrayPointer(x) + n, n);
  // x may alias rhs: b1 is read element by element before x1 overwrites it, b2 is consumed.
  x1 = (b1 - f.a12 * f.x2) / f.a11;
  xv = f.x2;
  return f.last_flag = SUNLS_SUCCESS;
}

sunindextype ls_last_flag(SUNLinearSolver ls) { return factor(ls).last_flag; }

int ls_free(SUNLinearSolver ls) {
  if (ls == nullptr) return SUNLS_SUCCESS;
  delete static_cast<Factor*>(ls->content);
  ls->content = nullptr;
  SUNLinSolFreeEmpty(ls);
  return SUNLS_SUCCESS;
}

}  // namespace

SUNMatrix make_second_order_matrix(int n, SUNContext ctx) {
  SUNMatrix m = SUNMatNewEmpty(ctx);
  if (m == nullptr) return nullptr;
  m->content = new (std::nothrow) Blocks(n);
  if (m->content == nullptr) {
    SUNMatFreeEmpty(m);
    return nullptr;
  }
  m->ops->getid = mat_id;
  m->ops->clone = mat_clone;
  m->ops->destroy = mat_destroy;
  m->ops->zero = mat_zero;
  m->ops->copy = mat_copy;
  m->ops->scaleadd = mat_scale_add;
  m->ops->scaleaddi = mat_scale_add_i;
  m->ops->matvec = mat_matvec;
  return m;
}

double* second_order_block_a(SUNMatrix m) { return blocks(m).p21.data(); }
double* second_order_block_b(SUNMatrix m) { return blocks(m).p22.data(); }
void second_order_set_upper(SUNMatrix m, double a11, double a12) {
  blocks(m).a11 = a11;
  blocks(m).a12 = a12;
}

SUNLinearSolver make_second_order_linear_solver(int n, SUNContext ctx) {
  SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
  if (ls == nullptr) return nullptr;
  ls->content = new (std::nothrow) Factor(n);
  if (ls->content == nullptr) {
    SUNLinSolFreeEmpty(ls);
    return nullptr;
  }
  ls->ops->gettype = ls_type;
  ls->ops->getid = ls_id;
  ls->ops->initialize = ls_initialize;
  ls->ops->setup = ls_setup;
  ls->ops->solve = ls_solve;
  ls->ops->lastflag = ls_last_flag;
  ls->ops->free = ls_free;
  return ls;
}

}  // namespace rotordem::stiff
