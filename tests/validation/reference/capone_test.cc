// Capone pi-film force against the published/derived oracles of docs/physics.md sections 1.1-1.3.
#include "reference/capone.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace rotordem::reference {
namespace {

constexpr double kPi = std::numbers::pi;
// docs/physics.md 1.2 table is printed with 8 decimals: half a unit of the last digit.
constexpr double kTableRounding = 0.5e-8;
// Requested agreement with the table beyond its rounding (docs/physics.md: 1e-8 relative).
constexpr double kTableRelTol = 1e-8;
// Closed forms of pure rotation are algebraically identical to Capone there: round-off only.
constexpr double kClosedFormRelTol = 1e-12;
// Composite Simpson with 20000 panels on the pressurised half-film: error ~1e-11 at eps <= 0.85.
constexpr double kQuadratureRelTol = 1e-9;
constexpr int kQuadraturePanels = 20000;
// Central differences with h = 1e-6 on forces up to ~50: truncation + round-off ~1e-8.
constexpr double kJacobianRelTol = 1e-6;

struct TableRow {
  double x, y, xp, yp, fx, fy;
};

// docs/physics.md section 1.2, "Reference values for unit tests".
constexpr TableRow kCaponeTable[] = {
    {0.5, 0.0, 0.0, 0.0, -1.77777778, 2.41839915},
    {0.0, -0.5, 0.0, 0.0, 2.41839915, 1.77777778},
    {0.3, -0.4, 0.0, 0.0, 0.86805266, 2.87326171},
    {0.3, -0.4, 0.1, 0.0, 0.02517659, 3.36187802},
    {0.3, -0.4, 0.0, 0.1, 0.89905195, 1.01870439},
    {0.3, -0.4, -0.1, 0.05, 1.38470380, 1.89042055},
    {-0.6, 0.2, 0.05, -0.2, -0.26495690, -0.82249242},
    {0.7, 0.1, 0.2, 0.2, -32.39816618, 1.07656218},
    {0.1, -0.85, 0.0, 0.0, 14.51687094, 42.93706987},
    {0.25, 0.0, 0.0, 0.125, 0.0, 0.0},
};

TEST(CaponeForce, MatchesPublishedTable) {
  for (const TableRow& r : kCaponeTable) {
    const Eigen::Vector2d f = capone_force(r.x, r.y, r.xp, r.yp);
    SCOPED_TRACE(testing::Message()
                 << "state (" << r.x << ", " << r.y << ", " << r.xp << ", " << r.yp << ")");
    EXPECT_NEAR(f.x(), r.fx, kTableRounding + kTableRelTol * std::abs(r.fx));
    EXPECT_NEAR(f.y(), r.fy, kTableRounding + kTableRelTol * std::abs(r.fy));
  }
}

TEST(CaponeForce, VanishesForHalfFrequencyWhirlAboutTheCentre) {
  // x = 2y', y = -2x' makes the pressure generator N(theta) vanish identically.
  EXPECT_EQ(capone_force(0.25, 0.0, 0.0, 0.125), Eigen::Vector2d::Zero());
  EXPECT_EQ(capone_force(0.3, -0.4, 0.2, 0.15), Eigen::Vector2d::Zero());
}

TEST(CaponeForce, PureRotationClosedForms) {
  for (const double eps : {0.05, 0.2, 0.5, 0.7, 0.8, 0.9, 0.95}) {
    for (const double phi : {0.0, 0.7, -1.3, 2.5, kPi, -kPi / 2.0}) {
      const Eigen::Vector2d e_r(std::cos(phi), std::sin(phi));
      const Eigen::Vector2d e_t(-std::sin(phi), std::cos(phi));
      const Eigen::Vector2d f = capone_force(eps * e_r.x(), eps * e_r.y(), 0.0, 0.0);
      const double q = 1.0 - eps * eps;
      const double f_r = -4.0 * eps * eps / (q * q);
      const double f_t = kPi * eps / std::pow(q, 1.5);
      SCOPED_TRACE(testing::Message() << "eps " << eps << " phi " << phi);
      EXPECT_NEAR(f.dot(e_r), f_r, kClosedFormRelTol * std::abs(f_r));
      EXPECT_NEAR(f.dot(e_t), f_t, kClosedFormRelTol * std::abs(f_t));
    }
  }
}

// Direct quadrature of the pi-film integral of section 1.1, f = -2 int_{N>0} N/H^3 (cos, sin).
Eigen::Vector2d pi_film_quadrature(double x, double y, double xp, double yp) {
  const double a = y + 2.0 * xp;     // cos(theta) coefficient of N
  const double b = -(x - 2.0 * yp);  // sin(theta) coefficient of N
  const double theta_n = std::atan2(b, a);
  const double lo = theta_n - 0.5 * kPi;
  const double h = kPi / kQuadraturePanels;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = 0; i <= kQuadraturePanels; ++i) {
    const double theta = lo + i * h;
    const double c = std::cos(theta);
    const double s = std::sin(theta);
    const double n = std::max(a * c + b * s, 0.0);
    const double hh = 1.0 - x * c - y * s;
    const double weight = (i == 0 || i == kQuadraturePanels) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += weight * n / (hh * hh * hh) * Eigen::Vector2d(c, s);
  }
  return -2.0 * (h / 3.0) * sum;
}

TEST(CaponeForce, EqualsDirectQuadratureOfThePiFilm) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> ecc(0.0, 0.85);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> vel(-0.3, 0.3);
  for (int k = 0; k < 200; ++k) {
    const double eps = ecc(rng);
    const double phi = angle(rng);
    const double x = eps * std::cos(phi);
    const double y = eps * std::sin(phi);
    const double xp = vel(rng);
    const double yp = vel(rng);
    const Eigen::Vector2d f = capone_force(x, y, xp, yp);
    const Eigen::Vector2d ref = pi_film_quadrature(x, y, xp, yp);
    EXPECT_LT((f - ref).norm(), kQuadratureRelTol * ref.norm())
        << "state (" << x << ", " << y << ", " << xp << ", " << yp << ")";
  }
}

// docs/physics.md section 1.3 table, Capone column: journal on +x, F in units mu omega R L^3 / C^2
// (= 4 sigma_F), with x' = epsdot/omega and y' = eps phidot/omega.
struct PolarRow {
  double eps, eps_rate, phi_rate, f_r, f_t, rounding;
};
constexpr PolarRow kPolarTable[] = {
    {0.5, 0.0, 0.0, -0.4444, 0.6046, 0.5e-4},  {0.5, 0.0, 0.25, -0.2222, 0.3023, 0.5e-4},
    {0.5, 0.05, 0.0, -0.7239, 0.6910, 0.5e-4}, {0.5, 0.2, 0.0, -1.8807, 0.8607, 0.5e-4},
    {0.5, -0.2, 0.0, 0.0540, 0.3485, 0.5e-4},  {0.8, 0.1, 0.1, -10.296, 3.3966, 0.5e-3},
    {0.3, 0.3, 0.0, -1.1688, 0.3638, 0.5e-4},
};

TEST(CaponeForce, MatchesPolarSqueezeTable) {
  for (const PolarRow& r : kPolarTable) {
    const Eigen::Vector2d f = 0.25 * capone_force(r.eps, 0.0, r.eps_rate, r.eps * r.phi_rate);
    SCOPED_TRACE(testing::Message()
                 << "eps " << r.eps << " epsdot " << r.eps_rate << " phidot " << r.phi_rate);
    EXPECT_NEAR(f.x(), r.f_r, r.rounding);
    EXPECT_NEAR(f.y(), r.f_t, r.rounding);
  }
}

// At a pure-rotation state the Capone force and the fixed-arc Ocvirk form (section 1.3a) agree to
// first order in the velocities (the arc boundary moves, but the pressure vanishes there), so the
// Jacobian follows from 1.3a and the pure-rotation closed forms in polar coordinates.
TEST(CaponeJacobian, MatchesPolarDerivativesAtPureRotation) {
  for (const double eps : {0.2, 0.5, 0.7, 0.8}) {
    for (const double phi : {0.0, -0.9, 2.2}) {
      const Eigen::Vector2d e_r(std::cos(phi), std::sin(phi));
      const Eigen::Vector2d e_t(-std::sin(phi), std::cos(phi));
      const double q = 1.0 - eps * eps;
      const double f_r = -4.0 * eps * eps / (q * q);
      const double f_t = kPi * eps / std::pow(q, 1.5);
      // Columns: radial displacement, tangential displacement, radial velocity, tangential
      // velocity.
      const Eigen::Vector2d d_radial(-8.0 * eps * (1.0 + eps * eps) / (q * q * q),
                                     kPi * (1.0 + 2.0 * eps * eps) / std::pow(q, 2.5));
      const Eigen::Vector2d d_tangential(-f_t / eps, f_r / eps);
      const Eigen::Vector2d d_radial_rate(-2.0 * kPi * (1.0 + 2.0 * eps * eps) / std::pow(q, 2.5),
                                          8.0 * eps / (q * q));
      const Eigen::Vector2d d_tangential_rate(8.0 * eps / (q * q), -2.0 * kPi / std::pow(q, 1.5));

      const FilmJacobian jac = capone_jacobian(FilmState(eps * e_r.x(), eps * e_r.y(), 0.0, 0.0));
      const Eigen::Matrix2d jp = jac.leftCols<2>();
      const Eigen::Matrix2d jv = jac.rightCols<2>();
      const auto to_polar = [&](const Eigen::Vector2d& v) {
        return Eigen::Vector2d(v.dot(e_r), v.dot(e_t));
      };
      const double scale = jac.norm();
      SCOPED_TRACE(testing::Message() << "eps " << eps << " phi " << phi);
      EXPECT_LT((to_polar(jp * e_r) - d_radial).norm(), kJacobianRelTol * scale);
      EXPECT_LT((to_polar(jp * e_t) - d_tangential).norm(), kJacobianRelTol * scale);
      EXPECT_LT((to_polar(jv * e_r) - d_radial_rate).norm(), kJacobianRelTol * scale);
      EXPECT_LT((to_polar(jv * e_t) - d_tangential_rate).norm(), kJacobianRelTol * scale);
    }
  }
}

TEST(CaponeForceScale, IsMuOmegaRLCubedOverFourCSquared) {
  // Reading A at 1000 rad/s: 1.76e-2 * 1000 * 0.04 * 0.016^3 / (4 * (0.25e-3)^2) = 11.5343... N.
  constexpr double kExpected = 1.76e-2 * 1000.0 * 0.04 * 0.016 * 0.016 * 0.016 / (4.0 * 0.0625e-6);
  EXPECT_DOUBLE_EQ(capone_force_scale(1.76e-2, 1000.0, 0.04, 0.016, 0.25e-3), kExpected);
}

}  // namespace
}  // namespace rotordem::reference
