#include "core/study/floquet.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "core/run/integrators/integrator.h"
#include "core/run/simulate.h"
#include "core/model/workspace.h"

namespace rotordem::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

class RevolutionMap {
 public:
  RevolutionMap(const Model& m, double omega, const FloquetOptions& o)
      : m_(m), ws_(m), omega_(omega), options_(o) {
    ws_.drive.omega_run = omega;
    ws_.drive.omega_start = omega;
    dt_ = kTwoPi / omega / o.steps_per_revolution;
    length_ = o.length_scale > 0.0 ? o.length_scale
                                   : (m.bearings.empty() ? 1e-3 : m.bearings.front().clearance);
  }

  int dimension() const { return 2 * m_.num_dof; }

  // One revolution from t = 0. False if the step failed (non-finite, penetration).
  bool advance(State& s) {
    s.t = 0.0;
    s.step = 0;
    start_integration(m_, options_.integrator, dt_, s, ws_, false);
    for (int i = 0; i < options_.steps_per_revolution; ++i) {
      if (!step(m_, s, ws_)) return false;
      ws_.refine = RefineReason::none;
      s.t = static_cast<double>(i + 1) * dt_;
    }
    s.t = 0.0;  // the section again
    s.step = 0;
    return true;
  }

  double scale(int k) const {
    const int d = k % m_.num_dof;
    const bool spin = d >= m_.num_translational_dof;
    const double position = spin ? 1.0 : length_;
    return k < m_.num_dof ? position : position * omega_;
  }
  Eigen::VectorXd pack(const State& s) const {
    Eigen::VectorXd z(dimension());
    for (int k = 0; k < m_.num_dof; ++k) {
      z[k] = s.q[k] / scale(k);
      z[m_.num_dof + k] = s.v[k] / scale(m_.num_dof + k);
    }
    return z;
  }
  void unpack(const Eigen::VectorXd& z, State& s) const {
    for (int k = 0; k < m_.num_dof; ++k) {
      s.q[k] = z[k] * scale(k);
      s.v[k] = z[m_.num_dof + k] * scale(m_.num_dof + k);
    }
  }

 private:
  const Model& m_;
  Workspace ws_;
  double omega_;
  FloquetOptions options_;
  double dt_ = 0.0;
  double length_ = 0.0;
};

}  // namespace

FloquetResult period_one_orbit(const Model& m, double speed_rpm, const FloquetOptions& options,
                               const State* guess) {
  FloquetResult out;
  out.speed_rpm = speed_rpm;
  const double omega = rpm_to_rad_s(speed_rpm);
  if (!(omega > 0.0) || m.num_dof == 0) {
    out.reason = "needs a positive speed and at least one degree of freedom";
    return out;
  }
  RevolutionMap map(m, omega, options);
  RunConfig cfg;
  cfg.speed_rpm = speed_rpm;
  State s = guess ? *guess : initial_state(m, cfg);
  s.contacts.assign(m.contacts.size(), ContactHistory{});
  for (int i = 0; i < options.warmup_revolutions; ++i) {
    if (!map.advance(s)) {
      out.reason = "the warm-up diverged";
      return out;
    }
  }
  const int n = map.dimension();
  Eigen::VectorXd z = map.pack(s);
  Eigen::MatrixXd jac(n, n);
  State probe = s;
  for (int it = 0; it < options.max_newton_iterations; ++it) {
    map.unpack(z, s);
    State image = s;
    if (!map.advance(image)) {
      out.reason = "the map diverged during Newton";
      return out;
    }
    const Eigen::VectorXd pz = map.pack(image);
    const Eigen::VectorXd residual = pz - z;
    out.residual = residual.cwiseAbs().maxCoeff();
    out.newton_iterations = it;
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd zj = z;
      zj[j] += options.difference_step;
      map.unpack(zj, probe);
      probe.contacts = s.contacts;
      if (!map.advance(probe)) {
        out.reason = "the map diverged in a difference";
        return out;
      }
      jac.col(j) = (map.pack(probe) - pz) / options.difference_step;
    }
    if (out.residual < options.newton_tolerance) {
      out.converged = true;
      break;
    }
    const Eigen::VectorXd dz =
        (jac - Eigen::MatrixXd::Identity(n, n)).fullPivLu().solve(-residual);
    z += dz;
  }
  if (!out.converged) {
    out.reason = "Newton did not converge (residual " + std::to_string(out.residual) + ")";
  }
  map.unpack(z, s);
  out.orbit = s;
  Eigen::EigenSolver<Eigen::MatrixXd> eig(jac, false);
  for (Eigen::Index k = 0; k < eig.eigenvalues().size(); ++k) out.multipliers.push_back(eig.eigenvalues()[k]);
  std::sort(out.multipliers.begin(), out.multipliers.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return std::abs(a) > std::abs(b);
            });
  out.max_modulus = out.multipliers.empty() ? 0.0 : std::abs(out.multipliers.front());
  out.most_negative_real = 0.0;
  for (const std::complex<double>& mu : out.multipliers) {
    if (std::fabs(mu.imag()) <= 1e-9 * std::max(1.0, std::abs(mu))) {
      out.most_negative_real = std::min(out.most_negative_real, mu.real());
    }
  }
  return out;
}

std::optional<FlipCrossing> period_doubling_speed(const Model& m, double rpm_low, double rpm_high,
                                                  double scan_step, double tolerance_rpm,
                                                  const FloquetOptions& options) {
  FloquetOptions opt = options;
  FloquetResult prev = period_one_orbit(m, rpm_low, opt);
  if (!prev.converged || prev.most_negative_real <= -1.0) return std::nullopt;
  // Continuation: each speed starts from the previous orbit with a short warm-up.
  FloquetOptions cont = opt;
  cont.warmup_revolutions = std::min(opt.warmup_revolutions, 20);
  for (double rpm = rpm_low + scan_step; rpm <= rpm_high + 1e-9; rpm += scan_step) {
    FloquetResult cur = period_one_orbit(m, rpm, cont, &prev.orbit);
    if (!cur.converged) return std::nullopt;
    if (cur.most_negative_real <= -1.0) {
      FlipCrossing c;
      c.below = prev;
      c.above = cur;
      while (c.above.speed_rpm - c.below.speed_rpm > tolerance_rpm) {
        // Secant on mu + 1 (a flip multiplier is smooth in the speed), kept inside the bracket.
        const double f_lo = c.below.most_negative_real + 1.0, f_hi = c.above.most_negative_real + 1.0;
        double mid = c.below.speed_rpm - f_lo * (c.above.speed_rpm - c.below.speed_rpm) / (f_hi - f_lo);
        const double lo = c.below.speed_rpm, hi = c.above.speed_rpm;
        if (!(mid > lo + 0.1 * (hi - lo) && mid < hi - 0.1 * (hi - lo))) mid = 0.5 * (lo + hi);
        FloquetResult r = period_one_orbit(m, mid, cont, &c.below.orbit);
        if (!r.converged) return std::nullopt;
        (r.most_negative_real > -1.0 ? c.below : c.above) = r;
      }
      const double f_lo = c.below.most_negative_real + 1.0, f_hi = c.above.most_negative_real + 1.0;
      c.speed_rpm = c.below.speed_rpm -
                    f_lo * (c.above.speed_rpm - c.below.speed_rpm) / (f_hi - f_lo);
      return c;
    }
    prev = cur;
  }
  return std::nullopt;
}

}  // namespace rotordem::core
