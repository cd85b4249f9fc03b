#include "core/model/shaft_reduction.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>

namespace rotordem::core {
namespace {

// A moment diagram that is linear between nodes, stored by its nodal values.
using Diagram = Eigen::VectorXd;

// Mohr's integral int a b / EI dz, exact for diagrams linear on every interval.
double mohr_integral(const ShaftBeam& shaft, const Diagram& a, const Diagram& b) {
  const std::vector<double>& z = shaft.positions();
  const std::vector<double>& ei = shaft.flexural_rigidity();
  double sum = 0.0;
  for (int i = 0; i + 1 < shaft.num_nodes(); ++i) {
    const double l = z[i + 1] - z[i];
    sum += l / (6.0 * ei[i]) *
           (2.0 * a[i] * b[i] + a[i] * b[i + 1] + a[i + 1] * b[i] + 2.0 * a[i + 1] * b[i + 1]);
  }
  return sum;
}

// Primary structure (hinges over the interior supports): moment of a unit load along +w at
// node j, in the M = EI w'' convention (negative under a load inside a span).
Diagram primary_load_diagram(const ShaftBeam& shaft, const std::vector<int>& supports, int j) {
  const std::vector<double>& z = shaft.positions();
  const int n = shaft.num_nodes();
  Diagram m = Diagram::Zero(n);
  const int first = supports.front();
  const int last = supports.back();
  if (j < first) {  // left overhang: cantilever moment, carried into the first span
    const int next = supports[1];
    for (int k = j; k <= first; ++k) m[k] = z[k] - z[j];
    const double m_support = z[first] - z[j];
    for (int k = first + 1; k <= next; ++k) {
      m[k] = m_support * (z[next] - z[k]) / (z[next] - z[first]);
    }
    return m;
  }
  if (j > last) {  // right overhang, mirrored
    const int prev = supports[supports.size() - 2];
    for (int k = last; k <= j; ++k) m[k] = z[j] - z[k];
    const double m_support = z[j] - z[last];
    for (int k = prev; k < last; ++k) {
      m[k] = m_support * (z[k] - z[prev]) / (z[last] - z[prev]);
    }
    return m;
  }
  // Inside the span [a, b]: simply supported.
  const auto upper = std::upper_bound(supports.begin(), supports.end(), j);
  const int b = *upper;
  const int a = *(upper - 1);
  const double l = z[b] - z[a];
  for (int k = a; k <= b; ++k) {
    m[k] = (k <= j) ? -(z[k] - z[a]) * (z[b] - z[j]) / l : -(z[j] - z[a]) * (z[b] - z[k]) / l;
  }
  return m;
}

// Unit moment over interior support t (index into supports), zero at its neighbours.
Diagram redundant_diagram(const ShaftBeam& shaft, const std::vector<int>& supports, int t) {
  const std::vector<double>& z = shaft.positions();
  Diagram m = Diagram::Zero(shaft.num_nodes());
  const int a = supports[t - 1], s = supports[t], b = supports[t + 1];
  for (int k = a; k <= s; ++k) m[k] = (z[k] - z[a]) / (z[s] - z[a]);
  for (int k = s; k <= b; ++k) m[k] = (z[b] - z[k]) / (z[b] - z[s]);
  return m;
}

// External force at node k implied by the nodal moments (the jump of dM/dz), along +w.
double nodal_force(const ShaftBeam& shaft, const Diagram& m, int k) {
  const std::vector<double>& z = shaft.positions();
  const int n = shaft.num_nodes();
  const double right = (k + 1 < n) ? (m[k + 1] - m[k]) / (z[k + 1] - z[k]) : 0.0;
  const double left = (k > 0) ? (m[k] - m[k - 1]) / (z[k] - z[k - 1]) : 0.0;
  return right - left;
}

void check_nodes(const ShaftBeam& shaft, const std::vector<int>& supports,
                 const std::vector<int>& loads) {
  const int n = shaft.num_nodes();
  if (supports.size() < 2) throw std::invalid_argument("reduce_spans: need at least two supports");
  for (std::size_t i = 0; i < supports.size(); ++i) {
    if (supports[i] < 0 || supports[i] >= n) {
      throw std::invalid_argument("reduce_spans: support node " + std::to_string(supports[i]) +
                                  " out of range");
    }
    if (i > 0 && supports[i] <= supports[i - 1]) {
      throw std::invalid_argument("reduce_spans: support nodes must be strictly increasing");
    }
  }
  std::vector<int> sorted = loads;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    throw std::invalid_argument("reduce_spans: duplicate load node");
  }
  for (int j : loads) {
    if (j < 0 || j >= n) {
      throw std::invalid_argument("reduce_spans: load node " + std::to_string(j) + " out of range");
    }
    if (std::binary_search(supports.begin(), supports.end(), j)) {
      throw std::invalid_argument("reduce_spans: load node " + std::to_string(j) + " is a support");
    }
  }
}

}  // namespace

SpanReduction reduce_spans(const ShaftBeam& shaft, std::vector<int> support_nodes,
                           std::vector<int> load_nodes) {
  check_nodes(shaft, support_nodes, load_nodes);
  SpanReduction r;
  r.support_nodes = std::move(support_nodes);
  r.load_nodes = std::move(load_nodes);
  const std::vector<int>& s = r.support_nodes;
  const int num_s = r.num_supports();
  const int num_p = r.num_loads();
  const int num_x = num_s - 2;  // redundants: moments over the interior supports

  std::vector<Diagram> primary(num_p), unit_moment(num_x);
  for (int j = 0; j < num_p; ++j) primary[j] = primary_load_diagram(shaft, s, r.load_nodes[j]);
  for (int t = 0; t < num_x; ++t) unit_moment[t] = redundant_diagram(shaft, s, t + 1);

  // Three-moment equations: delta X = -Delta (tridiagonal, symmetric positive definite).
  Eigen::MatrixXd delta = Eigen::MatrixXd::Zero(num_x, num_x);
  Eigen::MatrixXd load_terms(num_x, num_p);
  for (int t = 0; t < num_x; ++t) {
    for (int u = std::max(0, t - 1); u <= std::min(num_x - 1, t + 1); ++u) {
      delta(t, u) = mohr_integral(shaft, unit_moment[t], unit_moment[u]);
    }
    for (int j = 0; j < num_p; ++j) {
      load_terms(t, j) = mohr_integral(shaft, unit_moment[t], primary[j]);
    }
  }
  Eigen::MatrixXd redundants(num_x, num_p);
  if (num_x > 0) redundants = -delta.ldlt().solve(load_terms);

  r.support_moments.resize(num_s, num_p);
  r.reactions.resize(num_s, num_p);
  r.flexibility.resize(num_p, num_p);
  std::vector<Diagram> total(num_p);
  for (int j = 0; j < num_p; ++j) {
    total[j] = primary[j];
    for (int t = 0; t < num_x; ++t) total[j] += redundants(t, j) * unit_moment[t];
    for (int i = 0; i < num_s; ++i) {
      r.support_moments(i, j) = total[j][s[i]];
      r.reactions(i, j) = nodal_force(shaft, total[j], s[i]);
    }
  }
  for (int i = 0; i < num_p; ++i) {
    for (int j = 0; j < num_p; ++j)
      r.flexibility(i, j) = mohr_integral(shaft, total[j], primary[i]);
  }

  r.equivalent_stiffness.resize(num_p);
  r.equivalent_load_coefficients = Eigen::MatrixXd::Zero(num_p, num_p);
  for (int i = 0; i < num_p; ++i) {
    r.equivalent_stiffness[i] = 1.0 / r.flexibility(i, i);
    for (int j = 0; j < num_p; ++j) {
      if (j != i) r.equivalent_load_coefficients(i, j) = r.flexibility(i, j) / r.flexibility(i, i);
    }
  }
  return r;
}

Eigen::VectorXd SpanReduction::deflections(const Eigen::VectorXd& loads) const {
  return flexibility * loads;
}

Eigen::VectorXd SpanReduction::equivalent_loads(const Eigen::VectorXd& loads) const {
  return equivalent_load_coefficients * loads;
}

Eigen::VectorXd SpanReduction::support_reactions(const Eigen::VectorXd& loads) const {
  return reactions * loads;
}

Eigen::VectorXd SpanReduction::support_bending_moments(const Eigen::VectorXd& loads) const {
  return support_moments * loads;
}

}  // namespace rotordem::core
