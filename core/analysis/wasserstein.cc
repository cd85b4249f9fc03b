#include "core/analysis/wasserstein.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/analysis/random.h"

namespace rotordem::core::analysis {
namespace {

// c_d = E|e . s| for a uniform unit direction e and a unit vector s in d dimensions.
double mean_abs_projection(Eigen::Index d) {
  if (d == 1) return 1.0;
  const auto dd = static_cast<double>(d);
  return std::exp(std::lgamma(0.5 * dd) - std::lgamma(0.5 * (dd + 1.0))) /
         std::sqrt(std::numbers::pi);
}

// Unit directions, one per column.
Eigen::MatrixXd directions(Eigen::Index d, int num, std::uint64_t seed) {
  Eigen::MatrixXd e(d, num);
  if (d == 1) {
    e.setOnes();
  } else if (d == 2) {
    for (int j = 0; j < num; ++j) {
      const double angle = (j + 0.5) * std::numbers::pi / num;
      e(0, j) = std::cos(angle);
      e(1, j) = std::sin(angle);
    }
  } else {
    std::mt19937_64 rng(seed);
    for (int j = 0; j < num; ++j) {
      for (Eigen::Index i = 0; i < d; ++i) e(i, j) = standard_normal(rng);
      e.col(j).normalize();
    }
  }
  return e;
}

}  // namespace

double wasserstein_1d(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return 0.0;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  // Walk the merged support; between consecutive support points both CDFs are constant.
  const double wa = 1.0 / static_cast<double>(a.size());
  const double wb = 1.0 / static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double fa = 0.0, fb = 0.0, x = std::min(a[0], b[0]), sum = 0.0;
  while (i < a.size() || j < b.size()) {
    const double next = j >= b.size() || (i < a.size() && a[i] <= b[j]) ? a[i] : b[j];
    sum += std::abs(fa - fb) * (next - x);
    x = next;
    while (i < a.size() && a[i] == x) {
      fa += wa;
      ++i;
    }
    while (j < b.size() && b[j] == x) {
      fb += wb;
      ++j;
    }
  }
  return sum;
}

WassersteinResult sliced_wasserstein(const PointsView& a, const PointsView& b,
                                     const WassersteinOptions& options) {
  WassersteinResult res;
  if (a.cols() != b.cols() || a.cols() < 1 || options.num_projections < 1) {
    return fail(res, Status::invalid_argument,
                "clouds need the same number (>= 1) of columns and num_projections >= 1");
  }
  if (a.rows() < 1 || b.rows() < 1) {
    return fail(res, Status::insufficient_data, "each cloud needs at least one point");
  }
  if (!all_finite(a) || !all_finite(b)) {
    return fail(res, Status::non_finite, "a cloud contains NaN or Inf");
  }
  const int num = a.cols() == 1 ? 1 : options.num_projections;
  const Eigen::MatrixXd e = directions(a.cols(), num, options.seed);
  const Eigen::MatrixXd pa = a * e;  // N_a x M projections
  const Eigen::MatrixXd pb = b * e;
  std::vector<double> ca(static_cast<std::size_t>(a.rows()));
  std::vector<double> cb(static_cast<std::size_t>(b.rows()));
  double sum = 0.0;
  for (int j = 0; j < num; ++j) {
    Eigen::Map<Eigen::VectorXd>(ca.data(), a.rows()) = pa.col(j);
    Eigen::Map<Eigen::VectorXd>(cb.data(), b.rows()) = pb.col(j);
    sum += wasserstein_1d(ca, cb);
  }
  res.distance = sum / num / mean_abs_projection(a.cols());
  res.num_projections = num;
  res.status = Status::ok;
  return res;
}

WassersteinResult sliced_wasserstein_noise_floor(const PointsView& a, const PointsView& b,
                                                 const WassersteinOptions& options) {
  if (a.cols() != b.cols()) {
    WassersteinResult res;
    return fail(res, Status::invalid_argument, "clouds need the same number of columns");
  }
  const Eigen::Index total = a.rows() + b.rows();
  Eigen::MatrixXd even((total + 1) / 2, a.cols());
  Eigen::MatrixXd odd(total / 2, a.cols());
  for (Eigen::Index k = 0; k < total; ++k) {
    const auto row = k < a.rows() ? a.row(k) : b.row(k - a.rows());
    if (k % 2 == 0) {
      even.row(k / 2) = row;
    } else {
      odd.row(k / 2) = row;
    }
  }
  return sliced_wasserstein(even, odd, options);
}

}  // namespace rotordem::core::analysis
