#include "tests/analysis/signals.h"

#include <cmath>

namespace rotordem::core::analysis::testing {

Eigen::MatrixXd logistic_orbit(double r, double x0, int num_transient, int num) {
  double x = x0;
  for (int i = 0; i < num_transient; ++i) x = r * x * (1.0 - x);
  Eigen::MatrixXd out(num, 1);
  for (int i = 0; i < num; ++i) {
    out(i, 0) = x;
    x = r * x * (1.0 - x);
  }
  return out;
}

std::array<double, 3> Lorenz::rhs(const std::array<double, 3>& s) const {
  return {sigma * (s[1] - s[0]), s[0] * (rho - s[2]) - s[1], s[0] * s[1] - beta * s[2]};
}

void Lorenz::advance(std::array<double, 3>& s, double h, int num_steps) const {
  auto axpy = [](const std::array<double, 3>& a, double f, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[0] + f * b[0], a[1] + f * b[1], a[2] + f * b[2]};
  };
  for (int i = 0; i < num_steps; ++i) {
    const auto k1 = rhs(s);
    const auto k2 = rhs(axpy(s, 0.5 * h, k1));
    const auto k3 = rhs(axpy(s, 0.5 * h, k2));
    const auto k4 = rhs(axpy(s, h, k3));
    for (int j = 0; j < 3; ++j) s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
}

void Duffing::advance(std::array<double, 2>& s, std::vector<double>* samples) const {
  const double h = kTwoPi / steps_per_period;
  auto rhs = [this](double t, double x, double v) {
    return std::array<double, 2>{v, -damping * v - x * x * x + forcing * std::cos(t)};
  };
  for (int i = 0; i < steps_per_period; ++i) {
    const double t = i * h;
    const auto k1 = rhs(t, s[0], s[1]);
    const auto k2 = rhs(t + 0.5 * h, s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]);
    const auto k3 = rhs(t + 0.5 * h, s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]);
    const auto k4 = rhs(t + h, s[0] + h * k3[0], s[1] + h * k3[1]);
    s[0] += h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
    s[1] += h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
    if (samples != nullptr) samples->push_back(s[0]);
  }
}

Eigen::MatrixXd duffing_section(const Duffing& d, int num_transient, int num,
                                std::vector<double>* orbit) {
  std::array<double, 2> s{2.5, 0.0};
  for (int i = 0; i < num_transient; ++i) d.advance(s);
  Eigen::MatrixXd out(num, 2);
  for (int i = 0; i < num; ++i) {
    out(i, 0) = s[0];
    out(i, 1) = s[1];
    d.advance(s, orbit);
  }
  return out;
}

Eigen::MatrixXd torus_section(double rho, int num, double phase) {
  Eigen::MatrixXd out(num, 2);
  for (int k = 0; k < num; ++k) {
    const double t = phase + kTwoPi * rho * k;
    out(k, 0) = std::cos(t) + 0.2 * std::cos(2.0 * t);
    out(k, 1) = 0.8 * std::sin(t) + 0.1;
  }
  return out;
}

}  // namespace rotordem::core::analysis::testing
