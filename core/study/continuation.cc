#include "core/study/continuation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <utility>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "core/run/simulate.h"

namespace rotordem::core {

const char* to_string(BifurcationKind k) {
  switch (k) {
    case BifurcationKind::fold: return "fold";
    case BifurcationKind::period_doubling: return "period_doubling";
    case BifurcationKind::neimark_sacker: return "neimark_sacker";
  }
  return "unknown";
}

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A multiplier counts as real when its imaginary part is below this fraction of its modulus
// (the eigenvalues of a finite-difference Jacobian carry ~1e-8 noise).
constexpr double kRealTolerance = 1e-7;

bool is_real(const std::complex<double>& mu) {
  return std::fabs(mu.imag()) <= kRealTolerance * std::max(1.0, std::abs(mu));
}

// The engine's bookkeeping around the user's map: counts evaluations, keeps a reason.
class Evaluator {
 public:
  Evaluator(const PeriodicMap& map, const ContinuationOptions& o) : map_(map), o_(o) {}

  bool apply(const VectorXd& z, double u, VectorXd& image) {
    ++evaluations;
    std::string why;
    if (!map_.apply(z, u * o_.parameter_scale, image, why)) {
      reason = why.empty() ? "the map could not be evaluated" : why;
      return false;
    }
    if (!image.allFinite()) {
      reason = "the map returned a non-finite state";
      return false;
    }
    return true;
  }

  // P_z and P_u by forward differences around (z, u) whose image is pz.
  bool jacobian(const VectorXd& z, double u, const VectorXd& pz, MatrixXd& pzz, VectorXd& pu) {
    const int n = map_.dimension;
    pzz.resize(n, n);
    VectorXd image(n);
    for (int j = 0; j < n; ++j) {
      VectorXd zj = z;
      zj[j] += o_.difference_step;
      if (!apply(zj, u, image)) return false;
      pzz.col(j) = (image - pz) / o_.difference_step;
    }
    if (!apply(z, u + o_.difference_step, image)) return false;
    pu = (image - pz) / o_.difference_step;
    return true;
  }

  long evaluations = 0;
  std::string reason;

 private:
  const PeriodicMap& map_;
  const ContinuationOptions& o_;
};

// A converged point with its derivatives (what the next step and the test functions need).
struct Solved {
  VectorXd z;
  double u = 0.0;
  MatrixXd pzz;
  VectorXd pu;
  VectorXd tangent;  // unit, in (z, u)
  BranchPoint point;
};

void fill_multipliers(const MatrixXd& pzz, BranchPoint& bp) {
  Eigen::EigenSolver<MatrixXd> eig(pzz, false);
  bp.multipliers.clear();
  for (Eigen::Index k = 0; k < eig.eigenvalues().size(); ++k) bp.multipliers.push_back(eig.eigenvalues()[k]);
  std::sort(bp.multipliers.begin(), bp.multipliers.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return std::abs(a) > std::abs(b);
            });
  bp.num_unstable = 0;
  for (const auto& mu : bp.multipliers) bp.num_unstable += std::abs(mu) > 1.0 ? 1 : 0;
  bp.stable = bp.num_unstable == 0;
}

// The bordered matrix of the continuation: [P_z - I, P_u; t^T] ((n+1) x (n+1)).
MatrixXd bordered_matrix(const MatrixXd& pzz, const VectorXd& pu, const VectorXd& t) {
  const Eigen::Index n = pzz.rows();
  MatrixXd a(n + 1, n + 1);
  a.topLeftCorner(n, n) = pzz - MatrixXd::Identity(n, n);
  a.topRightCorner(n, 1) = pu;
  a.bottomRows(1) = t.transpose();
  return a;
}

// One Newton update of a pseudo-arclength corrector, y = (z, u): the bordered matrix times dy
// = (-(P(z) - z), -t . (y - y_pred)) (the last row holds y on the hyperplane through y_pred
// normal to t). False when the update is not finite.
bool bordered_newton_update(const VectorXd& z, const VectorXd& pz, const MatrixXd& pzz,
                            const VectorXd& pu, const VectorXd& t, const VectorXd& y_pred,
                            VectorXd& y) {
  const Eigen::Index n = z.size();
  VectorXd rhs(n + 1);
  rhs.head(n) = -(pz - z);
  rhs[n] = -t.dot(y - y_pred);
  y += bordered_matrix(pzz, pu, t).fullPivLu().solve(rhs);
  return y.allFinite();
}

// The tangent: [P_z - I, P_u; t_prev^T] t = [0; 1], normalised and oriented along t_prev.
VectorXd tangent_of(const MatrixXd& pzz, const VectorXd& pu, const VectorXd& t_prev) {
  const Eigen::Index n = pzz.rows();
  VectorXd rhs = VectorXd::Zero(n + 1);
  rhs[n] = 1.0;
  VectorXd t = bordered_matrix(pzz, pu, t_prev).fullPivLu().solve(rhs);
  t.normalize();
  if (t.dot(t_prev) < 0.0) t = -t;
  return t;
}

double flip_test(const BranchPoint& bp) {
  double sign = 1.0, nearest = std::numeric_limits<double>::infinity();
  for (const auto& mu : bp.multipliers) {
    const std::complex<double> f = 1.0 + mu;
    if (is_real(mu)) sign *= f.real() < 0.0 ? -1.0 : 1.0;  // complex pairs: |1 + mu|^2 > 0
    nearest = std::min(nearest, std::abs(f));
  }
  return sign * nearest;
}

int unstable_complex(const BranchPoint& bp) {
  int count = 0;
  for (const auto& mu : bp.multipliers) count += (!is_real(mu) && std::abs(mu) > 1.0) ? 1 : 0;
  return count;
}

double ns_test(const BranchPoint& bp) {
  double best = std::numeric_limits<double>::infinity(), value = 0.0;
  for (const auto& mu : bp.multipliers) {
    if (is_real(mu)) continue;
    const double d = std::abs(mu) - 1.0;
    if (std::fabs(d) < best) {
      best = std::fabs(d);
      value = d;
    }
  }
  return value;
}

double test_value(BifurcationKind kind, const Solved& s) {
  switch (kind) {
    case BifurcationKind::fold: return s.tangent[s.tangent.size() - 1];
    case BifurcationKind::period_doubling: return flip_test(s.point);
    case BifurcationKind::neimark_sacker: return ns_test(s.point);
  }
  return 0.0;
}

class Tracer {
 public:
  Tracer(const PeriodicMap& map, const ContinuationOptions& o) : map_(map), o_(o), eval_(map, o) {}

  // Newton at fixed u.
  bool fix_parameter(VectorXd z, double u, Solved& out, std::string& reason) {
    const int n = map_.dimension;
    VectorXd pz(n);
    MatrixXd pzz;
    VectorXd pu;
    for (int it = 0; it <= o_.max_corrector_iterations; ++it) {
      if (!eval_.apply(z, u, pz)) {
        reason = eval_.reason;
        return false;
      }
      const double residual = (pz - z).cwiseAbs().maxCoeff();
      if (!eval_.jacobian(z, u, pz, pzz, pu)) {
        reason = eval_.reason;
        return false;
      }
      if (residual < o_.corrector_tolerance) {
        out.z = z;
        out.u = u;
        out.pzz = pzz;
        out.pu = pu;
        out.point.corrector_iterations = it;
        out.point.residual = residual;
        finish(out);
        return true;
      }
      z += (pzz - MatrixXd::Identity(n, n)).fullPivLu().solve(-(pz - z));
    }
    reason = "Newton at the start speed did not converge in " +
             std::to_string(o_.max_corrector_iterations) + " iterations";
    return false;
  }

  // The first tangent at a solved point: P_u direction solved through, oriented by `direction`.
  void initial_tangent(Solved& s) {
    const int n = map_.dimension;
    VectorXd t(n + 1);
    t.head(n) = (s.pzz - MatrixXd::Identity(n, n)).fullPivLu().solve(-s.pu);
    t[n] = 1.0;
    t.normalize();
    if (o_.direction < 0) t = -t;
    s.tangent = t;
    s.point.tangent_p = t[n];
  }

  // Predictor from `from` by arclength h along from.tangent, then the pseudo-arclength
  // corrector (chord Newton with from's Jacobian, refreshed when the residual stalls).
  bool step(const Solved& from, double h, Solved& out) {
    const int n = map_.dimension;
    const VectorXd& t = from.tangent;
    VectorXd y(n + 1);
    y.head(n) = from.z;
    y[n] = from.u;
    const VectorXd y_pred = y + h * t;
    y = y_pred;
    MatrixXd pzz = from.pzz;
    VectorXd pu = from.pu;
    VectorXd pz(n);
    double last = std::numeric_limits<double>::infinity();
    for (int it = 0; it <= o_.max_corrector_iterations; ++it) {
      const VectorXd z = y.head(n);
      if (!eval_.apply(z, y[n], pz)) return false;
      const double residual = (pz - z).cwiseAbs().maxCoeff();
      if (residual < o_.corrector_tolerance) {
        out.z = z;
        out.u = y[n];
        if (!eval_.jacobian(out.z, out.u, pz, out.pzz, out.pu)) return false;
        out.point.corrector_iterations = it;
        out.point.residual = residual;
        out.tangent = tangent_of(out.pzz, out.pu, t);
        finish(out);
        return true;
      }
      if (it > 0 && residual > 0.3 * last) {
        if (!eval_.jacobian(z, y[n], pz, pzz, pu)) return false;
      }
      last = residual;
      if (!bordered_newton_update(z, pz, pzz, pu, t, y_pred, y)) return false;
    }
    return false;
  }

  // The first point of the branch that leaves a pitchfork of this map at (z0, u0) along v
  // (unit, in z): Newton on P(z) = z with v . (z - z0) = h, the speed free, the Jacobian
  // evaluated afresh at every iterate (at the pitchfork itself it is singular). `out` gets the
  // tangent oriented away from the pitchfork (positive along v).
  bool switch_step(const VectorXd& z0, double u0, const VectorXd& v, double h, Solved& out) {
    const int n = map_.dimension;
    VectorXd t = VectorXd::Zero(n + 1);
    t.head(n) = v;
    VectorXd y(n + 1);
    y.head(n) = z0 + h * v;
    y[n] = u0;
    const VectorXd y_pred = y;
    VectorXd pz(n), pu;
    MatrixXd pzz;
    for (int it = 0; it <= 2 * o_.max_corrector_iterations; ++it) {
      const VectorXd z = y.head(n);
      if (!eval_.apply(z, y[n], pz)) return false;
      if (!eval_.jacobian(z, y[n], pz, pzz, pu)) return false;
      const double residual = (pz - z).cwiseAbs().maxCoeff();
      if (residual < o_.corrector_tolerance) {
        out.z = z;
        out.u = y[n];
        out.pzz = pzz;
        out.pu = pu;
        out.point.corrector_iterations = it;
        out.point.residual = residual;
        out.tangent = tangent_of(pzz, pu, t);
        finish(out);
        return true;
      }
      if (!bordered_newton_update(z, pz, pzz, pu, t, y_pred, y)) return false;
    }
    return false;
  }

  // A converged point from outside (a bifurcation point of another map) with its Jacobian.
  void adopt(Solved& s) const { finish(s); }

  // Refines the bracket (left, right) of test function `kind` to the tolerance.
  BifurcationPoint locate(BifurcationKind kind, const Solved& left, const Solved& right, double h) {
    BifurcationPoint bp;
    bp.kind = kind;
    double s_lo = 0.0, s_hi = h;
    double g_lo = test_value(kind, left), g_hi = test_value(kind, right);
    Solved best = std::fabs(g_lo) < std::fabs(g_hi) ? left : right;
    const double scale = std::fabs(o_.parameter_scale);
    int it = 0;
    for (; it < o_.max_locate_iterations && (s_hi - s_lo) * scale > o_.locate_tolerance; ++it) {
      double s = s_lo - g_lo * (s_hi - s_lo) / (g_hi - g_lo);
      const double w = s_hi - s_lo;
      if (!(s > s_lo + 0.1 * w && s < s_hi - 0.1 * w)) s = 0.5 * (s_lo + s_hi);
      Solved trial;
      if (!step(left, s, trial)) {
        bp.note = "a trial point inside the bracket did not converge";
        break;
      }
      const double g = test_value(kind, trial);
      if ((g < 0.0) == (g_lo < 0.0)) {
        s_lo = s;
        g_lo = g;
      } else {
        s_hi = s;
        g_hi = g;
      }
      best = trial;
    }
    bp.located = (s_hi - s_lo) * scale <= o_.locate_tolerance;
    if (!bp.located && bp.note.empty()) bp.note = "the bracket was not refined to the tolerance";
    // The last trial is within the bracket; for a fold, p of every point in the bracket is
    // within (s_hi - s_lo) * scale of the turning point.
    bp.point = best.point;
    bp.p = best.point.p;
    bp.p_uncertainty = (s_hi - s_lo) * scale;
    return bp;
  }

  long evaluations() const { return eval_.evaluations; }
  const std::string& reason() const { return eval_.reason; }

 private:
  void finish(Solved& s) const {
    s.point.p = s.u * o_.parameter_scale;
    s.point.z = s.z;
    if (s.tangent.size() == map_.dimension + 1) s.point.tangent_p = s.tangent[map_.dimension];
    fill_multipliers(s.pzz, s.point);
  }

  const PeriodicMap& map_;
  const ContinuationOptions& o_;
  Evaluator eval_;
};

}  // namespace

FixedPointResult correct_at_parameter(const PeriodicMap& map, const Eigen::VectorXd& z0, double p,
                                      const ContinuationOptions& options) {
  FixedPointResult out;
  Tracer tracer(map, options);
  Solved s;
  out.converged = tracer.fix_parameter(z0, p / options.parameter_scale, s, out.reason);
  if (out.converged) {
    out.point = s.point;
    out.jacobian = s.pzz;
  }
  return out;
}

namespace {
void trace(Tracer& tracer, Solved cur, const ContinuationOptions& o, Branch& branch,
           const std::function<bool(const Solved&, std::string&)>& stop = {});
}  // namespace

Branch continue_branch(const PeriodicMap& map, const Eigen::VectorXd& z0, double p0,
                       const ContinuationOptions& o) {
  Branch branch;
  Tracer tracer(map, o);
  Solved cur;
  std::string reason;
  if (map.dimension <= 0 || static_cast<int>(z0.size()) != map.dimension) {
    branch.stop_reason = "the start state does not match the map's dimension";
    return branch;
  }
  if (!tracer.fix_parameter(z0, p0 / o.parameter_scale, cur, reason)) {
    branch.stop_reason = "no fixed point at the start: " + reason;
    branch.map_evaluations = tracer.evaluations();
    return branch;
  }
  tracer.initial_tangent(cur);
  branch.points.push_back(cur.point);
  trace(tracer, std::move(cur), o, branch);
  return branch;
}

namespace {

// Continues `branch` (its last point is `cur`, with its tangent) until the parameter leaves the
// range, the corrector fails or max_points is reached; locates the bifurcations on the way.
void trace(Tracer& tracer, Solved cur, const ContinuationOptions& o, Branch& branch,
           const std::function<bool(const Solved&, std::string&)>& stop) {
  double h = o.initial_step;
  while (static_cast<int>(branch.points.size()) < o.max_points) {
    Solved next;
    if (!tracer.step(cur, h, next)) {
      h *= 0.5;
      if (h < o.min_step) {
        branch.stop_reason = "the corrector failed down to the minimum step near p = " +
                             std::to_string(cur.point.p) +
                             (tracer.reason().empty() ? std::string()
                                                      : " (last map failure: " + tracer.reason() + ")");
        break;
      }
      continue;
    }
    // Bifurcations between cur and next.
    const int index = static_cast<int>(branch.points.size()) - 1;
    const BifurcationKind kinds[] = {BifurcationKind::fold, BifurcationKind::period_doubling};
    for (BifurcationKind k : kinds) {
      if ((test_value(k, cur) < 0.0) != (test_value(k, next) < 0.0)) {
        BifurcationPoint b = tracer.locate(k, cur, next, h);
        b.after_index = index;
        branch.bifurcations.push_back(b);
      }
    }
    const int complex_change = unstable_complex(next.point) - unstable_complex(cur.point);
    if (complex_change != 0 && complex_change == next.point.num_unstable - cur.point.num_unstable) {
      // A complex pair crossed the circle (two real multipliers that collide outside it and
      // turn complex change the complex count but not the unstable count: not a bifurcation).
      // Located on |mu| - 1 of the pair nearest the circle (its sign differs across the pair's
      // crossing); if not, the bracket itself is reported.
      BifurcationPoint b;
      if ((ns_test(cur.point) < 0.0) != (ns_test(next.point) < 0.0)) {
        b = tracer.locate(BifurcationKind::neimark_sacker, cur, next, h);
      } else {
        b.kind = BifurcationKind::neimark_sacker;
        b.point = next.point;
        b.p = 0.5 * (cur.point.p + next.point.p);
        b.p_uncertainty = 0.5 * std::fabs(next.point.p - cur.point.p);
        b.note = "complex pairs changed together; bracket only";
      }
      b.after_index = index;
      branch.bifurcations.push_back(b);
    }
    branch.points.push_back(next.point);
    cur = std::move(next);
    if (cur.point.p < o.p_min || cur.point.p > o.p_max) {
      branch.reached_end = true;
      branch.stop_reason = "the parameter left the range";
      break;
    }
    if (stop && stop(cur, branch.stop_reason)) break;
    if (cur.point.corrector_iterations <= 2) h = std::min(o.max_step, 1.5 * h);
    if (cur.point.corrector_iterations >= 5) h = std::max(o.min_step, 0.5 * h);
  }
  if (branch.stop_reason.empty()) branch.stop_reason = "the maximum number of points was reached";
  branch.map_evaluations = tracer.evaluations();
}

}  // namespace

Branch switch_at_period_doubling(const PeriodicMap& map_n, const PeriodicMap& map_2n,
                                 const BifurcationPoint& pd, const ContinuationOptions& o) {
  Branch branch;
  if (pd.kind != BifurcationKind::period_doubling || map_n.dimension <= 0 ||
      map_2n.dimension != map_n.dimension ||
      static_cast<int>(pd.point.z.size()) != map_n.dimension) {
    branch.stop_reason = "not a period doubling of a branch of this map";
    return branch;
  }
  const int n = map_n.dimension;
  // The critical direction: the real eigenvector of P_z at the flip (multiplier -1).
  Tracer tracer_n(map_n, o);
  Solved at;
  std::string reason;
  if (!tracer_n.fix_parameter(pd.point.z, pd.p / o.parameter_scale, at, reason)) {
    branch.stop_reason = "the period-doubling point could not be corrected: " + reason;
    branch.map_evaluations = tracer_n.evaluations();
    return branch;
  }
  Eigen::EigenSolver<MatrixXd> eig(at.pzz, true);
  Eigen::Index k_best = -1;
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < eig.eigenvalues().size(); ++k) {
    const std::complex<double> mu = eig.eigenvalues()[k];
    if (!is_real(mu)) continue;
    if (std::abs(mu + 1.0) < best) {
      best = std::abs(mu + 1.0);
      k_best = k;
    }
  }
  if (k_best < 0) {
    branch.stop_reason = "no real multiplier near -1 at the period-doubling point";
    branch.map_evaluations = tracer_n.evaluations();
    return branch;
  }
  VectorXd v = eig.eigenvectors().col(k_best).real();
  v.normalize();
  // On the 2N map the flip is a pitchfork: the bifurcation point itself (Jacobian P_z^2 by the
  // chain rule, P(z*) = z*) is the branch's first point; the second lies on v . (z - z*) = h.
  Tracer tracer(map_2n, o);
  Solved first;
  first.z = at.z;
  first.u = at.u;
  first.pzz = at.pzz * at.pzz;
  first.pu = at.pzz * at.pu + at.pu;
  first.tangent = VectorXd::Zero(n + 1);
  first.tangent.head(n) = v;
  first.point.residual = at.point.residual;
  tracer.adopt(first);
  branch.points.push_back(first.point);
  Solved next;
  double h = o.initial_step;
  while (!tracer.switch_step(at.z, at.u, v, h, next)) {
    h *= 0.5;
    if (h < o.min_step) {
      branch.stop_reason = "no period-2N orbit found next to the period doubling (" +
                           tracer.reason() + ")";
      branch.map_evaluations = tracer.evaluations() + tracer_n.evaluations();
      return branch;
    }
  }
  branch.points.push_back(next.point);
  // The period-2N orbit is a pair of points z, P_N(z); it merges into a period-N orbit where
  // their split |P_N(z) - z| returns to 0 (at another period doubling of the period-N branch,
  // or back at this one from the other side: the branch is then a closed loop). Stop there.
  Evaluator split_eval(map_n, o);
  VectorXd image(n);
  const auto split = [&](const Solved& s) {
    return split_eval.apply(s.z, s.u, image) ? (image - s.z).cwiseAbs().maxCoeff()
                                             : std::numeric_limits<double>::quiet_NaN();
  };
  const double first_split = split(next);
  double largest = first_split;
  const auto merged = [&](const Solved& s, std::string& why) {
    const double d = split(s);
    largest = std::max(largest, d);
    if (largest > 2.0 * first_split && d < 0.5 * first_split) {
      why = "the period-2N orbit merged with a period-N orbit near p = " +
            std::to_string(s.point.p) + " (a period doubling of the period-N branch)";
      return true;
    }
    return false;
  };
  trace(tracer, std::move(next), o, branch, merged);
  branch.map_evaluations += tracer_n.evaluations() + split_eval.evaluations;
  return branch;
}

// ---- DEM client ----

namespace {

struct DemScaling {
  const Model* m = nullptr;
  double length = 0.0, omega = 0.0;
  double scale(int k) const { return k < m->num_dof ? length : length * omega; }
};

}  // namespace

DemSpeedMap dem_speed_map(const Model& m, int revolutions, double reference_rpm,
                          const FloquetOptions& options) {
  DemScaling sc;
  sc.m = &m;
  sc.length = options.length_scale > 0.0
                  ? options.length_scale
                  : (m.bearings.empty() ? 1e-3 : m.bearings.front().clearance);
  sc.omega = rpm_to_rad_s(reference_rpm);
  const int nd = m.num_dof;
  DemSpeedMap out;
  out.map.dimension = 2 * nd;
  RunConfig cfg;
  cfg.speed_rpm = reference_rpm;
  const State base = initial_state(m, cfg);
  out.pack = [sc, nd](const State& s) {
    VectorXd z(2 * nd);
    for (int k = 0; k < nd; ++k) {
      z[k] = s.q[k] / sc.scale(k);
      z[nd + k] = s.v[k] / sc.scale(nd + k);
    }
    return z;
  };
  out.unpack = [sc, nd, base](const VectorXd& z) {
    State s = base;
    for (int k = 0; k < nd; ++k) {
      s.q[k] = z[k] * sc.scale(k);
      s.v[k] = z[nd + k] * sc.scale(nd + k);
    }
    s.t = 0.0;
    s.step = 0;
    s.contacts.assign(s.contacts.size(), ContactHistory{});
    return s;
  };
  const auto unpack = out.unpack;
  const auto pack = out.pack;
  const Model* model = &m;
  const bool spin = m.num_dof > m.num_translational_dof;
  out.map.apply = [model, unpack, pack, revolutions, options, spin](
                      const VectorXd& z, double rpm, VectorXd& image, std::string& reason) {
    if (spin) {
      reason = "the scene has free-spin DOFs, whose angle is not periodic as a coordinate";
      return false;
    }
    if (!(rpm > 0.0)) {
      reason = "the speed reached " + std::to_string(rpm) + " rpm";
      return false;
    }
    State s = unpack(z);
    if (!advance_revolutions(*model, rpm, revolutions, options, s)) {
      reason = "a step failed (non-finite state or penetration) at " + std::to_string(rpm) + " rpm";
      return false;
    }
    image = pack(s);
    return true;
  };
  return out;
}

std::vector<double> dem_orbit_peak_eccentricity(const Model& m, const State& section,
                                                double speed_rpm, int revolutions,
                                                const FloquetOptions& options) {
  std::vector<double> peak(m.bearings.size(), 0.0);
  auto position = [&m](const State& s, int e) -> Vec2 {
    const int d = m.dof[e];
    return d < 0 ? m.rest_position[e] : Vec2{s.q[d], s.q[d + 1]};
  };
  const std::function<void(const State&)> each = [&](const State& s) {
    for (std::size_t b = 0; b < m.bearings.size(); ++b) {
      const Bearing& br = m.bearings[b];
      const Vec2 j = position(s, br.journal), h = position(s, br.housing);
      const double e = std::hypot(j[0] - h[0], j[1] - h[1]) / br.clearance;
      peak[b] = std::max(peak[b], e);
    }
  };
  State s = section;
  if (!advance_revolutions(m, speed_rpm, revolutions, options, s, &each)) return {};
  return peak;
}

}  // namespace rotordem::core
