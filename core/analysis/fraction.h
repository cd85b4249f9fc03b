// Nearest simple fraction p/q of a real number, for naming spectral lines and rotation numbers.
//
// Method: exhaustive search over denominators q = 1..max_denominator with p = round(x q); the
// fraction with the smallest |x - p/q| wins, the smaller q on a tie (so 0.5 is 1/2, not 2/4).
// For q <= 16 this is 16 candidates and needs no continued-fraction machinery; it returns the
// same answer as the best rational approximation of the Stern-Brocot tree bounded by q.
//
// Symbols: x the ratio (e.g. line frequency / running frequency, or a rotation number),
// p/q in lowest terms, error = x - p/q.
#pragma once

#include <string>

namespace rotordem::core::analysis {

struct Fraction {
  long p = 0;
  long q = 1;
  double error = 0.0;  // x - p/q
};

// max_denominator >= 1 (smaller values are treated as 1). x must be finite.
Fraction nearest_fraction(double x, int max_denominator);

// "1X", "1/2X", "3/2X", "2X", "0X": a line at (p/q) times the running frequency.
std::string harmonic_label(const Fraction& f);

}  // namespace rotordem::core::analysis
