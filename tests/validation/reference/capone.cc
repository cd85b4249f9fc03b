#include "reference/capone.h"

#include <cmath>
#include <numbers>

namespace rotordem::reference {

Eigen::Vector2d capone_force(double x, double y, double xp, double yp) {
  const double a_x = x - 2.0 * yp;  // (x - 2y'), the cos-theta coefficient of -N(theta)
  const double a_y = y + 2.0 * xp;  // (y + 2x')
  const double amplitude = std::sqrt(a_x * a_x + a_y * a_y);
  if (amplitude == 0.0) return Eigen::Vector2d::Zero();  // pure half-frequency whirl: no pressure
  const double alpha = std::atan2(-a_y, -a_x);
  const double ca = std::cos(alpha);
  const double sa = std::sin(alpha);
  const double q = 1.0 - x * x - y * y;
  const double sqrt_q = std::sqrt(q);
  const double u = y * ca - x * sa;
  const double w = x * ca + y * sa;
  const double g = (2.0 / sqrt_q) * (0.5 * std::numbers::pi + std::atan(u / sqrt_q));
  const double v = (2.0 + u * g) / q;
  const double s = w / (1.0 - w * w);
  const double scale = -amplitude / q;
  return {scale * (3.0 * x * v - g * sa - 2.0 * s * ca),
          scale * (3.0 * y * v + g * ca - 2.0 * s * sa)};
}

FilmJacobian capone_jacobian(const FilmState& s, double step) {
  FilmJacobian jac;
  for (int j = 0; j < 4; ++j) {
    FilmState plus = s;
    FilmState minus = s;
    plus[j] += step;
    minus[j] -= step;
    jac.col(j) = (capone_force(plus) - capone_force(minus)) / (2.0 * step);
  }
  return jac;
}

double capone_force_scale(double viscosity, double omega, double journal_radius,
                          double bearing_length, double radial_clearance) {
  return viscosity * omega * journal_radius * bearing_length * bearing_length * bearing_length /
         (4.0 * radial_clearance * radial_clearance);
}

}  // namespace rotordem::reference
