// Signals with known answers for the analysis tests: maps and flows integrated here, with no
// dependency on the simulation engine.
#pragma once

#include <Eigen/Core>
#include <array>
#include <numbers>
#include <vector>

namespace rotordem::core::analysis::testing {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Golden-ratio rotation number (sqrt(5) - 1) / 2: the "most irrational" winding.
inline constexpr double kGolden = 0.6180339887498949;

// Logistic map x <- r x (1 - x): num samples after num_transient iterates, as an N x 1 matrix.
Eigen::MatrixXd logistic_orbit(double r, double x0, int num_transient, int num);

// Lorenz system x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z.
struct Lorenz {
  double sigma = 10.0;
  double rho = 28.0;
  double beta = 8.0 / 3.0;
  std::array<double, 3> rhs(const std::array<double, 3>& s) const;
  // num_steps classic RK4 steps of size h.
  void advance(std::array<double, 3>& s, double h, int num_steps) const;
};

// Forced Duffing oscillator x'' + damping x' + x^3 = forcing cos t (Ueda's strange attractor at
// damping 0.05, forcing 7.5). State (x, x') at t = 2 pi k; advance() integrates one forcing
// period with RK4.
struct Duffing {
  double damping = 0.05;
  double forcing = 7.5;
  int steps_per_period = 256;
  // One forcing period from phase 0; if `samples` is non-null, x at each step is appended.
  void advance(std::array<double, 2>& s, std::vector<double>* samples = nullptr) const;
};

// Stroboscopic (once per period) samples of the Duffing attractor after num_transient periods,
// N x 2 (x, x'); `orbit` (optional) receives x at every RK4 step of the recorded periods.
Eigen::MatrixXd duffing_section(const Duffing& d, int num_transient, int num,
                                std::vector<double>* orbit = nullptr);

// A point set winding on a closed, non-circular curve with rotation number rho:
// P_k = (cos t_k + 0.2 cos 2 t_k, 0.8 sin t_k + 0.1), t_k = phase + 2 pi rho k.
Eigen::MatrixXd torus_section(double rho, int num, double phase = 0.0);

}  // namespace rotordem::core::analysis::testing
