#include "core/analysis/fraction.h"

#include <cmath>
#include <numeric>

namespace rotordem::core::analysis {

Fraction nearest_fraction(double x, int max_denominator) {
  Fraction best{std::lround(x), 1, x - static_cast<double>(std::lround(x))};
  for (long q = 2; q <= max_denominator; ++q) {
    const long p = std::lround(x * static_cast<double>(q));
    const double err = x - static_cast<double>(p) / static_cast<double>(q);
    if (std::abs(err) < std::abs(best.error)) best = {p, q, err};
  }
  const long g = std::gcd(best.p, best.q);
  if (g > 1) {
    best.p /= g;
    best.q /= g;
  }
  return best;
}

std::string harmonic_label(const Fraction& f) {
  if (f.q == 1) return std::to_string(f.p) + "X";
  return std::to_string(f.p) + "/" + std::to_string(f.q) + "X";
}

}  // namespace rotordem::core::analysis
