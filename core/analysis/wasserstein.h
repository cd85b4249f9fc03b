// Sliced Wasserstein-1 distance between two point clouds, e.g. chaotic Poincare clouds from two
// step sizes (dt and dt/2), where point-by-point comparison is meaningless.
//
// Method. The Wasserstein-1 distance of two 1-D empirical distributions is exact and cheap:
// W1(a, b) = integral |F_a(x) - F_b(x)| dx (F the empirical CDFs), computed by merging the sorted
// samples, for any sizes. For a d-dimensional cloud we project on unit directions e_j and
// average (Rabin, Peyre, Delon & Bernot, SSVM 2011; Bonneel et al., J. Math. Imaging Vis. 51
// (2015) 22):
//
//   SW1(a, b) = (1 / c_d) (1/M) sum_j W1(a . e_j, b . e_j),   c_d = E|e . s| for |s| = 1,
//
// with c_1 = 1, c_2 = 2/pi, c_d = Gamma(d/2) / (sqrt(pi) Gamma((d+1)/2)). The 1/c_d
// normalisation makes a pure translation by s cost |s|_2, like exact W1, so the number reads in
// the cloud's units. Directions: in 2-D, M equally spaced angles (j + 1/2) pi / M (no randomness;
// the translation is then exact to O(1/M^2)); in d >= 3, M Gaussian directions from a fixed seed.
//
// Why sliced and not exact W1: exact W1 needs an assignment problem, O(N^3) for N ~ 1000-5000
// points; SW1 is O(M N log N), accepts unequal sizes, and is a metric equivalent to W1 on
// bounded sets. It underestimates W1 for differences that only show in the joint distribution
// of coordinates, which Poincare clouds of two step sizes rarely have.
//
// Noise floor. Two finite samples of the same distribution are at SW1 ~ N^{-1/2} times the
// cloud's size, not 0. sliced_wasserstein_noise_floor() pools both clouds, splits the pool by
// alternating rows and returns the distance of the halves: a differences-from-nothing level to
// compare a distance against.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/analysis/common.h"

namespace rotordem::core::analysis {

struct WassersteinOptions {
  int num_projections = 128;               // M
  std::uint64_t seed = 0x5eed5eed5eedULL;  // directions for d >= 3
};

struct WassersteinResult {
  Status status = Status::insufficient_data;
  std::string reason;
  double distance = 0.0;  // SW1, in the units of the points
  int num_projections = 0;
};

// Exact W1 of two 1-D samples (any sizes >= 1); takes copies because it sorts.
double wasserstein_1d(std::vector<double> a, std::vector<double> b);

// SW1 of two clouds with the same number of columns d >= 1 and >= 1 row each.
WassersteinResult sliced_wasserstein(const PointsView& a, const PointsView& b,
                                     const WassersteinOptions& options = {});

// SW1 of the two alternating halves of the pooled clouds (needs >= 2 rows in total).
WassersteinResult sliced_wasserstein_noise_floor(const PointsView& a, const PointsView& b,
                                                 const WassersteinOptions& options = {});

}  // namespace rotordem::core::analysis
