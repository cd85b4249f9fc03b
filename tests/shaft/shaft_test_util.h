// Shared fixtures for the shaft tests: meshes of continuous beams, the runtime operator on
// rigid supports (partitioned K), and the classical three-moment solution (docs/physics.md §4.6)
// written out independently of core/.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "core/model/shaft_beam.h"

namespace rotordem::test {

// A shaft mesh: nodes, EI per interval, support nodes and the mid-span node of each span.
struct Mesh {
  std::vector<double> z;
  std::vector<double> ei;
  std::vector<int> supports;
  std::vector<int> midspans;
  core::ShaftBeam beam() const { return core::ShaftBeam(z, ei); }
};

// Spans of the given lengths and EI, span s cut into divisions[s] equal intervals (the
// mid-span is a node when that is even), pinned at every span end. Optional overhangs
// (length, divisions) at the left and right.
inline Mesh continuous_beam(const std::vector<double>& spans, const std::vector<double>& span_ei,
                            const std::vector<int>& divisions, double left_overhang = 0.0,
                            double right_overhang = 0.0, int overhang_divisions = 1) {
  Mesh m;
  double z0 = 0.0;
  m.z.push_back(z0);
  if (left_overhang > 0.0) {
    for (int i = 1; i <= overhang_divisions; ++i) {
      m.z.push_back(z0 + left_overhang * i / overhang_divisions);
      m.ei.push_back(span_ei.front());
    }
    z0 += left_overhang;
  }
  m.supports.push_back(static_cast<int>(m.z.size()) - 1);
  for (std::size_t s = 0; s < spans.size(); ++s) {
    for (int i = 1; i <= divisions[s]; ++i) {
      m.z.push_back(z0 + spans[s] * i / divisions[s]);
      m.ei.push_back(span_ei[s]);
      if (2 * i == divisions[s]) m.midspans.push_back(static_cast<int>(m.z.size()) - 1);
    }
    z0 += spans[s];
    m.supports.push_back(static_cast<int>(m.z.size()) - 1);
  }
  if (right_overhang > 0.0) {
    for (int i = 1; i <= overhang_divisions; ++i) {
      m.z.push_back(z0 + right_overhang * i / overhang_divisions);
      m.ei.push_back(span_ei.back());
    }
  }
  return m;
}

// The same number of divisions in every span.
inline Mesh continuous_beam(const std::vector<double>& spans, const std::vector<double>& span_ei,
                            int divisions, double left_overhang = 0.0, double right_overhang = 0.0,
                            int overhang_divisions = 1) {
  return continuous_beam(spans, span_ei, std::vector<int>(spans.size(), divisions), left_overhang,
                         right_overhang, overhang_divisions);
}

// The runtime operator on rigid pins: K_ff w_f = P_f with w = 0 at the supports.
struct OperatorStatics {
  Eigen::VectorXd w;        // nodal deflections [m]
  Eigen::VectorXd forces;   // K w: external force at every node (the reaction at a support)
  Eigen::VectorXd moments;  // EI w'' at every node, from ShaftBeam::bending_moments
};

inline OperatorStatics operator_statics(const core::ShaftBeam& beam,
                                        const std::vector<int>& supports,
                                        const Eigen::VectorXd& nodal_loads) {
  const int n = beam.num_nodes();
  const Eigen::MatrixXd k = beam.stiffness_matrix();
  std::vector<bool> fixed(n, false);
  for (int s : supports) fixed[s] = true;
  std::vector<int> free;
  for (int i = 0; i < n; ++i) {
    if (!fixed[i]) free.push_back(i);
  }
  const int nf = static_cast<int>(free.size());
  Eigen::MatrixXd kff(nf, nf);
  Eigen::VectorXd pf(nf);
  for (int i = 0; i < nf; ++i) {
    pf[i] = nodal_loads[free[i]];
    for (int j = 0; j < nf; ++j) kff(i, j) = k(free[i], free[j]);
  }
  const Eigen::VectorXd wf = kff.partialPivLu().solve(pf);
  OperatorStatics out;
  out.w = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < nf; ++i) out.w[free[i]] = wf[i];
  out.forces = k * out.w;
  out.moments.resize(n);
  beam.bending_moments(out.w.data(), out.moments.data());
  return out;
}

// Classical continuous beam (docs/physics.md §4.6): pinned supports 0..N, span i of length L_i and
// uniform EI_i, point loads anywhere. Sagging-positive moments, reactions opposing the load
// positive, deflections positive along the load.
struct PointLoad {
  int span;  // 0-based
  double a;  // distance from the span's left support [m]
  double p;  // [N]
};

struct ClassicalSolution {
  Eigen::VectorXd support_moments;       // sagging-positive, N + 1 values
  Eigen::VectorXd reactions;             // opposing the load positive
  std::vector<double> load_deflections;  // at each load point, along the load
};

inline ClassicalSolution classical_three_moment(const std::vector<double>& l,
                                                const std::vector<double>& ei,
                                                const std::vector<PointLoad>& loads) {
  const int num_spans = static_cast<int>(l.size());
  const int num_x = num_spans - 1;
  // M_{i-1} L_i/EI_i + 2 M_i (L_i/EI_i + L_{i+1}/EI_{i+1}) + M_{i+1} L_{i+1}/EI_{i+1}
  //   = -6 A_i a_i/(L_i EI_i) - 6 A_{i+1} b_{i+1}/(L_{i+1} EI_{i+1}),
  // 6 A a / L = P a b (L + a) / L (left span of the support), 6 A b / L = P a b (L + b) / L.
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(num_x, num_x);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(num_x);
  for (int i = 0; i < num_x; ++i) {  // equation at interior support i + 1
    const double fl = l[i] / ei[i], fr = l[i + 1] / ei[i + 1];
    a(i, i) = 2.0 * (fl + fr);
    if (i > 0) a(i, i - 1) = fl;
    if (i + 1 < num_x) a(i, i + 1) = fr;
    for (const PointLoad& q : loads) {
      const double span_l = l[q.span], b = span_l - q.a;
      if (q.span == i) rhs[i] -= q.p * q.a * b * (span_l + q.a) / span_l / ei[i];
      if (q.span == i + 1) rhs[i] -= q.p * q.a * b * (span_l + b) / span_l / ei[i + 1];
    }
  }
  ClassicalSolution out;
  out.support_moments = Eigen::VectorXd::Zero(num_spans + 1);
  if (num_x > 0) out.support_moments.segment(1, num_x) = a.partialPivLu().solve(rhs);
  const Eigen::VectorXd& m = out.support_moments;
  // Reactions: each span is simply supported under its loads and end moments.
  out.reactions = Eigen::VectorXd::Zero(num_spans + 1);
  for (int s = 0; s < num_spans; ++s) {
    const double dm = (m[s + 1] - m[s]) / l[s];  // sagging M(L) = M(0) + R_left L - P b
    out.reactions[s] += dm;
    out.reactions[s + 1] -= dm;
  }
  for (const PointLoad& q : loads) {
    const double b = l[q.span] - q.a;
    out.reactions[q.span] += q.p * b / l[q.span];
    out.reactions[q.span + 1] += q.p * q.a / l[q.span];
  }
  // Deflection at x in a simple span: loads (x <= a: P b x (L^2 - b^2 - x^2)/(6 L EI), mirrored
  // for x > a) plus sagging end moments (M_r x (L^2 - x^2) + M_l (L-x)(L^2 - (L-x)^2))/(6 L EI).
  for (const PointLoad& q : loads) {
    const int s = q.span;
    const double span_l = l[s], x = q.a;
    double d = 0.0;
    for (const PointLoad& o : loads) {
      if (o.span != s) continue;
      const double ob = span_l - o.a;
      if (x <= o.a) {
        d += o.p * ob * x * (span_l * span_l - ob * ob - x * x) / (6.0 * span_l * ei[s]);
      } else {
        const double xr = span_l - x;
        d += o.p * o.a * xr * (span_l * span_l - o.a * o.a - xr * xr) / (6.0 * span_l * ei[s]);
      }
    }
    const double xr = span_l - x;
    d += (m[s + 1] * x * (span_l * span_l - x * x) + m[s] * xr * (span_l * span_l - xr * xr)) /
         (6.0 * span_l * ei[s]);
    out.load_deflections.push_back(d);
  }
  return out;
}

// max |a - b| / max |b|: the relative difference of two matrices in the max norm.
inline double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace rotordem::test
