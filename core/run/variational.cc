// The variational (tangent) equations along a bdf trajectory: see variational.h.
#include "core/run/variational.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/forces/dynamics.h"
#include "core/run/integrators/dopri5.h"
#include "core/run/integrators/implicit.h"
#include "core/run/run_loop.h"

namespace rotordem::core {

namespace {

// The saltation's one-sided fields are taken this fraction of a revolution before and after
// the root (and twice that, extrapolated linearly to the root, so the continuous part of the
// field cancels to O(tau^2)): far above the root's location error (CVODE: ~100 round-offs of
// t), far below the time over which the field changes.
constexpr double kSaltationTimeFraction = 1e-6;
// A root whose radial speed n . f- is below this fraction of |n| |v| is a grazing touch: its
// saltation is unbounded and not applied.
constexpr double kGrazingCosine = 1e-6;
// Increment of the root function's gradient, a fraction of the length scale (the gap is a
// distance: its central difference is exact to (increment / distance)^2).
constexpr double kGapGradientIncrement = 1e-7;

}  // namespace

VariationalAdvancer::VariationalAdvancer(const Model& m, double omega, double length,
                                         double tolerance, double tangent_tolerance)
    : m_(m), ws_(m), omega_(omega), length_(length) {
  period_ = detail::kTwoPi / omega;
  ws_.drive.omega_run = omega;
  ws_.drive.omega_start = omega;
  ws_.set_step(0.0);
  ws_.integrator = IntegratorKind::bdf;
  const StiffSolverFactory factory = stiff_solver_factory();
  if (factory == nullptr || !(omega > 0.0) || !(length > 0.0)) return;
  const double scale = error_length_scale(m);
  sys_ = std::make_unique<FirstOrderSystem>(m, ws_);
  sys_->typical_q = scale;
  sys_->typical_v = scale * omega;
  const int n = m.num_dof;
  StiffOptions opt;
  opt.atol.resize(sys_->size());
  opt.tangent_atol.resize(sys_->size());
  for (int d = 0; d < n; ++d) {
    const bool translational = d < m.num_translational_dof;
    const double unit = translational ? scale : 1.0;
    opt.atol[d] = tolerance * unit;
    opt.atol[n + d] = tolerance * unit * omega;
    const double w_unit = translational ? length : 1.0;  // |w| = 1 in units of length
    opt.tangent_atol[d] = tangent_tolerance * w_unit;
    opt.tangent_atol[n + d] = tangent_tolerance * w_unit * omega;
  }
  opt.h_max = detail::kAdaptiveMaxStepFraction * period_;
  solver_ = factory(*sys_, opt);
  const int size = sys_->size();
  y_.assign(size, 0.0);
  yp_.assign(size, 0.0);
  f0_.assign(size, 0.0);
  far_.assign(size, 0.0);
  fm_.assign(size, 0.0);
  fp_.assign(size, 0.0);
  g_.assign(sys_->num_roots(), 0.0);
  gp_.assign(sys_->num_roots(), 0.0);
  grad_.assign(n, 0.0);
  // The solver integrates a tangent if it accepts one (a probe at the model's rest state).
  State rest;
  rest.q = m.q0;
  rest.v = m.v0;
  sys_->pack(rest, y_.data());
  available_ = solver_ != nullptr && solver_->reset(0.0, y_.data()) &&
               solver_->reset_tangent(initial_tangent().data());
  if (!available_ && solver_ != nullptr) error_ = solver_->last_error();
}

VariationalAdvancer::~VariationalAdvancer() = default;

std::int64_t VariationalAdvancer::steps() const { return solver_ ? solver_->steps() : 0; }

Eigen::VectorXd VariationalAdvancer::initial_tangent() const {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(2 * m_.num_dof);
  for (int d = 0; d < m_.num_translational_dof; ++d) w[d] = length_;
  const double n = norm(w);
  if (n > 0.0) w /= n;
  return w;
}

double VariationalAdvancer::norm(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  const int n = m_.num_dof;
  const double vscale = length_ * omega_;
  double sum = 0.0;
  for (int d = 0; d < m_.num_translational_dof; ++d) {
    const double a = w[d] / length_, b = w[n + d] / vscale;
    sum += a * a + b * b;
  }
  return std::sqrt(sum);
}

bool VariationalAdvancer::restart(double t, const Eigen::VectorXd& w) {
  if (solver_->reset(t, y_.data()) && solver_->reset_tangent(w.data())) return true;
  error_ = "the stiff solver could not restart with the tangent: " + solver_->last_error();
  return false;
}

void VariationalAdvancer::commit_histories(State& s, double h) {
  if (m_.contacts.empty()) return;
  ws_.fault = StepFault::none;
  evaluate_forces(m_, s.t, s.q, s.v, s.contacts, h, ws_, ws_.force);
  s.contacts = ws_.trial_contacts;
  sys_->committed = s.contacts;
}

void VariationalAdvancer::saltation(double t, Eigen::VectorXd& w) {
  const int n = m_.num_dof, size = 2 * n, nr = sys_->num_roots();
  if (nr == 0) return;
  // The root that fired: the gap closest to zero.
  sys_->roots(t, y_.data(), g_.data());
  int j = 0;
  for (int c = 1; c < nr; ++c) {
    if (std::fabs(g_[c]) < std::fabs(g_[j])) j = c;
  }
  // f- and f+: the field at y -+ tau f and -+ 2 tau f, extrapolated to the root.
  const double tau = kSaltationTimeFraction * period_;
  sys_->rhs(t, y_.data(), f0_.data());
  auto one_side = [&](double sign, std::vector<double>& out) {
    for (int k = 1; k <= 2; ++k) {
      for (int i = 0; i < size; ++i) yp_[i] = y_[i] + sign * k * tau * f0_[i];
      sys_->rhs(t + sign * k * tau, yp_.data(), k == 1 ? out.data() : far_.data());
    }
    for (int i = 0; i < size; ++i) out[i] = 2.0 * out[i] - far_[i];
  };
  one_side(-1.0, fm_);
  one_side(+1.0, fp_);
  // n = grad g_j over q (the gap depends on positions only).
  const double hq = kGapGradientIncrement * sys_->typical_q;
  for (int d = 0; d < n; ++d) {
    yp_ = y_;
    yp_[d] = y_[d] + hq;
    sys_->roots(t, yp_.data(), gp_.data());
    const double plus = gp_[j];
    yp_[d] = y_[d] - hq;
    sys_->roots(t, yp_.data(), gp_.data());
    grad_[d] = (plus - gp_[j]) / (2.0 * hq);
  }
  double n_f = 0.0, n_w = 0.0, n_n = 0.0, v_v = 0.0;
  for (int d = 0; d < n; ++d) {
    n_f += grad_[d] * fm_[d];  // fm_'s q part is the velocity
    n_w += grad_[d] * w[d];
    n_n += grad_[d] * grad_[d];
    v_v += fm_[d] * fm_[d];
  }
  if (!(std::fabs(n_f) > kGrazingCosine * std::sqrt(n_n * v_v))) {
    ++grazing_;
    return;
  }
  const double before = norm(w);
  for (int i = 0; i < size; ++i) fp_[i] = (fp_[i] - fm_[i]) * n_w / n_f;  // the jump of w
  const double jump = norm(Eigen::Map<const Eigen::VectorXd>(fp_.data(), size));
  for (int i = 0; i < size; ++i) w[i] += fp_[i];
  if (before > 0.0) max_saltation_ = std::max(max_saltation_, jump / before);
}

double VariationalAdvancer::advance(State& s, Eigen::VectorXd& w) {
  constexpr double kFailed = std::numeric_limits<double>::quiet_NaN();
  if (!available_) return kFailed;
  const double t0 = s.t, t_end = t0 + period_;
  const double t_tol = detail::kLandingTolerance * detail::kAdaptiveMinStepFraction * period_;
  if (s.contacts.size() != m_.contacts.size()) s.contacts.assign(m_.contacts.size(), {});
  s.v_half.resize(0);
  sys_->committed = s.contacts;
  sys_->pack(s, y_.data());
  double log_growth = 0.0;
  const double w0 = norm(w);
  if (!(w0 > 0.0) || !std::isfinite(w0)) return kFailed;
  w /= w0;
  if (!restart(t0, w)) return kFailed;
  double t = t0;
  while (true) {
    const double t_prev = t;
    const StiffStepStatus st = solver_->step(t_end, &t, y_.data());
    if (st == StiffStepStatus::failure) {
      error_ = "the stiff solver failed on the tangent revolution: " + solver_->last_error();
      return kFailed;
    }
    if (!solver_->tangent(w.data())) {
      error_ = "the stiff solver returned no tangent";
      return kFailed;
    }
    sys_->unpack(y_.data(), t, s);
    ++s.step;
    if (!std::isfinite(s.q.sum() + s.v.sum())) {
      error_ = "non-finite state on the tangent revolution";
      return kFailed;
    }
    commit_histories(s, t - t_prev);
    if (st == StiffStepStatus::root) {
      ++roots_;
      saltation(t, w);
      const double nw = norm(w);
      if (!(nw > 0.0) || !std::isfinite(nw)) return kFailed;
      log_growth += std::log(nw);
      w /= nw;
      if (!restart(t, w)) return kFailed;
    }
    if (t >= t_end - t_tol) break;
  }
  sys_->unpack(y_.data(), t_end, s);
  const double nw = norm(w);
  if (!(nw > 0.0) || !std::isfinite(nw)) return kFailed;
  w /= nw;
  return log_growth + std::log(nw);
}

}  // namespace rotordem::core
