// Run-up / coast-down (core/study/runup.h) on a linear Jeffcott rotor:
//  1. the DEM run-up against an independent integration of the Jeffcott's complex equation
//     m z'' + c z' + k z = m_u e (Omega^2 - i alpha) e^{i phi} (fine-step RK4 in this file),
//     order-tracked the same way: checks the drive ramp, the unbalance's alpha term, the
//     resampling on the shaft angle and the window phase bookkeeping;
//  2. a slow run-up against the steady-state FRF closed form, away from resonance, converging
//     as the rate goes to 0;
//  3. the transient passage of the resonance (Lewis 1932; Markert & Seidler 2001): the faster
//     the run-up, the later (higher speed) and lower the peak; a coast-down peaks below the
//     critical speed; both converge to the steady peak as the rate goes to 0. No closed form of
//     the passage is used: the checks are the direction and the convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <iostream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "core/study/runup.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using cd = std::complex<double>;
using testing::compile_or_throw;
using testing::jeffcott;
using testing::rad_s_to_rpm;

constexpr double kMass = 1.0;          // [kg]
constexpr double kStiffness = 1.0e6;   // [N/m] -> omega_n = 1000 rad/s
constexpr double kOmegaN = 1000.0;     // [rad/s]
constexpr double kZeta = 0.05;
constexpr double kUnbalance = 1.0e-5;  // [kg m] -> e = 1e-5 m
constexpr double kE = kUnbalance / kMass;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

double damping() { return 2.0 * kZeta * std::sqrt(kStiffness * kMass); }

cd frf(double omega) {  // steady x-amplitude/phase: X = m_u e W^2 / (k - m W^2 + i c W)
  return kUnbalance * omega * omega / cd(kStiffness - kMass * omega * omega, damping() * omega);
}

RunupOptions options(double r_from, double r_to, double rate_rpm_per_s) {
  RunupOptions o;
  o.from_rpm = rad_s_to_rpm(r_from * kOmegaN);
  o.to_rpm = rad_s_to_rpm(r_to * kOmegaN);
  o.rate_rpm_per_s = rate_rpm_per_s;
  o.elements = {"rotor"};
  return o;
}

const OrderTrack& track(const RunupResult& r, const std::string& channel, double order) {
  for (const OrderTrack& t : r.orders) {
    if (t.channel == channel && t.order == order) return t;
  }
  throw std::runtime_error("no track " + channel);
}

// ---- 1. against the independent complex-ODE integration ----

// The reference: z(t) from the steady orbit at the start speed, RK4 with h = period / 4000 at
// the top speed, Hermite-interpolated at the angle samples; x = Re z tracked exactly as the
// header describes (Hann window, bins of the window).
std::vector<cd> reference_order1(const RunupOptions& o) {
  const double w0 = o.from_rpm * kTwoPi / 60, w1 = o.to_rpm * kTwoPi / 60;
  const double a = o.rate_rpm_per_s * kTwoPi / 60;
  const double T = (w1 - w0) / a;
  auto omega = [&](double t) { return t < T ? w0 + a * t : w1; };
  auto phase = [&](double t) { return t < T ? w0 * t + 0.5 * a * t * t : w0 * T + 0.5 * a * T * T + w1 * (t - T); };
  auto accel = [&](double t) { return t < T ? a : 0.0; };
  auto rhs = [&](double t, cd z, cd v) {
    const double W = omega(t);
    const cd f = kUnbalance * cd(W * W, -accel(t)) * std::polar(1.0, phase(t));
    return (f - damping() * v - kStiffness * z) / kMass;
  };
  const double h = kTwoPi / std::max(w0, w1) / 4000.0;
  cd z = frf(w0), v = cd(0, w0) * z;
  const int spr = o.samples_per_revolution;
  const double dphi = kTwoPi / spr;
  std::vector<double> xs{z.real()};
  long next = 1;
  const long steps = static_cast<long>(std::ceil(T / h));
  for (long i = 0; i < steps; ++i) {
    const double t = static_cast<double>(i) * h;
    const cd z0 = z, v0 = v;
    const cd k1z = v, k1v = rhs(t, z, v);
    const cd k2z = v + 0.5 * h * k1v, k2v = rhs(t + 0.5 * h, z + 0.5 * h * k1z, v + 0.5 * h * k1v);
    const cd k3z = v + 0.5 * h * k2v, k3v = rhs(t + 0.5 * h, z + 0.5 * h * k2z, v + 0.5 * h * k2v);
    const cd k4z = v + h * k3v, k4v = rhs(t + h, z + h * k3z, v + h * k3v);
    z += h / 6 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
    v += h / 6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    while (static_cast<double>(next) * dphi <= phase(t + h)) {
      // time of the angle sample on the quadratic phase
      const double target = static_cast<double>(next) * dphi;
      const double tau = (-w0 + std::sqrt(w0 * w0 + 2 * a * target)) / a;
      const double s = (tau - t) / h, s2 = s * s, s3 = s2 * s;
      xs.push_back(((2 * s3 - 3 * s2 + 1) * z0 + (s3 - 2 * s2 + s) * h * v0 +
                    (-2 * s3 + 3 * s2) * z + (s3 - s2) * h * v).real());
      ++next;
    }
  }
  const int n = o.window_revolutions * spr, hop = o.hop_revolutions * spr;
  std::vector<cd> out;
  for (std::size_t start = 0; start + n <= xs.size(); start += hop) {
    cd acc = 0;
    double sw = 0;
    for (int j = 0; j < n; ++j) {
      const double w = 0.5 * (1 - std::cos(kTwoPi * j / n));
      acc += w * xs[start + j] * std::polar(1.0, -dphi * static_cast<double>(start + j));
      sw += w;
    }
    out.push_back(2.0 * acc / sw);
  }
  return out;
}

// DEM (RK4 at 400 steps per revolution of the top speed) vs the reference at 4000: the DEM
// step's error (omega dt)^4 ~ 6e-6 relative, with the Hermite resampling O(dt^4) alike.
constexpr double kReferenceTolerance = 1e-4;  // of the peak amplitude

TEST(Runup, MatchesIndependentIntegrationThroughResonance) {
  auto model = compile_or_throw(jeffcott(kMass, kStiffness, damping(), kUnbalance));
  for (const double rate : {20000.0, -20000.0}) {  // rpm/s: eta = alpha / omega_n^2 = 2.1e-3
    const RunupOptions o = rate > 0 ? options(0.6, 1.4, rate) : options(1.4, 0.6, rate);
    const RunupResult r = runup(*model, o);
    ASSERT_EQ(r.status, RunupResult::Status::completed) << r.reason;
    const std::vector<cd> ref = reference_order1(o);
    const OrderTrack& t = track(r, "rotor.x", 1.0);
    ASSERT_EQ(t.amplitude.size(), ref.size());
    double peak = 0, worst = 0;
    for (const cd& x : ref) peak = std::max(peak, std::abs(x));
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const cd dem = std::polar(t.amplitude[i], t.phase_deg[i] * std::numbers::pi / 180);
      worst = std::max(worst, std::abs(dem - ref[i]) / peak);
    }
    std::cout << "rate " << rate << " rpm/s: " << ref.size() << " windows, worst |X_dem - X_ref| / "
              << "peak = " << worst << "\n";
    EXPECT_LT(worst, kReferenceTolerance);
  }
}

// ---- 2. slow run-up vs the steady FRF ----

// Away from resonance (r <= 0.7, r >= 1.4) the quasi-steady error at a rate R is of the order
// of alpha / (zeta omega_n^2) (the alpha term of the force and the lag of a response whose
// time constant is 1 / (zeta omega_n)): 2e-3 at the slowest rate here (measured 4e-4).
constexpr double kFrfAmplitudeTolerance = 2e-3;  // relative
constexpr double kFrfPhaseToleranceDeg = 0.2;

struct FrfError {
  double amplitude = 0, phase_deg = 0;
};

FrfError frf_error(const Model& m, double r_from, double r_to, double rate) {
  const RunupResult res = runup(m, options(r_from, r_to, rate));
  EXPECT_EQ(res.status, RunupResult::Status::completed) << res.reason;
  const OrderTrack& t = track(res, "rotor.x", 1.0);
  FrfError e;
  for (std::size_t i = 0; i < t.amplitude.size(); ++i) {
    const cd x = frf(res.window_speed_rpm[i] * kTwoPi / 60);
    e.amplitude = std::max(e.amplitude, std::fabs(t.amplitude[i] / std::abs(x) - 1));
    double d = t.phase_deg[i] - std::arg(x) * 180 / std::numbers::pi;
    d = std::remainder(d, 360.0);
    e.phase_deg = std::max(e.phase_deg, std::fabs(d));
  }
  return e;
}

TEST(Runup, SlowRunupMatchesSteadyFrfAwayFromResonance) {
  auto model = compile_or_throw(jeffcott(kMass, kStiffness, damping(), kUnbalance));
  for (const auto& [lo, hi] : {std::pair{0.3, 0.7}, std::pair{1.4, 2.0}}) {
    const FrfError fast = frf_error(*model, lo, hi, 4000.0);
    const FrfError slow = frf_error(*model, lo, hi, 1000.0);
    std::cout << "r " << lo << ".." << hi << ": 4000 rpm/s amplitude " << fast.amplitude
              << " phase " << fast.phase_deg << " deg; 1000 rpm/s amplitude " << slow.amplitude
              << " phase " << slow.phase_deg << " deg\n";
    EXPECT_LT(slow.amplitude, kFrfAmplitudeTolerance);
    EXPECT_LT(slow.phase_deg, kFrfPhaseToleranceDeg);
    // Convergence as rate -> 0: four times slower, the error at least halves.
    EXPECT_LT(slow.amplitude, 0.5 * fast.amplitude);
    EXPECT_LT(slow.phase_deg, 0.5 * fast.phase_deg);
  }
}

// ---- 3. transient passage ----

// eta = alpha / omega_n^2 = 1e-4 with zeta = 0.05: the quasi-steady peak moves by O(eta / zeta^2)
// ~ 4e-2 of the half-power band 2 zeta, i.e. ~ 0.4 % of the speed.
constexpr double kSlowPassageTolerance = 1e-2;

TEST(Runup, FasterPassageLagsAndLowersThePeak) {
  auto model = compile_or_throw(jeffcott(kMass, kStiffness, damping(), kUnbalance));
  // Steady peak of the unbalance response: r = 1 / sqrt(1 - 2 zeta^2), A = e / (2 zeta sqrt(1 - zeta^2)).
  const double r_peak = 1.0 / std::sqrt(1 - 2 * kZeta * kZeta);
  const double a_peak = kE / (2 * kZeta * std::sqrt(1 - kZeta * kZeta));
  const double steady_rpm = rad_s_to_rpm(r_peak * kOmegaN);
  // Peak speeds move away from the steady peak monotonically with the rate (up for a run-up,
  // down for a coast-down) and the peak amplitude falls monotonically with the rate. (At the
  // slowest rate the run-up peak is 0.2 % above the steady one and the coast-down 0.4 % below:
  // a first-order effect in the rate, so the amplitude is compared between rates, not with the
  // steady value, and the convergence is checked separately.)
  const double inf = std::numeric_limits<double>::infinity();
  double last_up = steady_rpm, last_amp_up = inf;
  double last_down = steady_rpm, last_amp_down = inf;
  std::vector<double> shift_up, shift_down, amp_up, amp_down;
  for (const double rate : {1000.0, 4000.0, 16000.0, 64000.0}) {
    const RunupResult up = runup(*model, options(0.6, 1.4, rate));
    const RunupResult down = runup(*model, options(1.4, 0.6, -rate));
    ASSERT_EQ(up.status, RunupResult::Status::completed) << up.reason;
    ASSERT_EQ(down.status, RunupResult::Status::completed) << down.reason;
    const OrderTrack& tu = track(up, "rotor.x", 1.0);
    const OrderTrack& td = track(down, "rotor.x", 1.0);
    std::cout << "rate " << rate << " rpm/s (eta " << rate * kTwoPi / 60 / (kOmegaN * kOmegaN)
              << "): run-up peak " << tu.peak_speed_rpm << " rpm, A/e " << tu.peak_amplitude / kE
              << "; coast-down peak " << td.peak_speed_rpm << " rpm, A/e "
              << td.peak_amplitude / kE << " (steady " << steady_rpm << " rpm, " << a_peak / kE
              << ")\n";
    EXPECT_GT(tu.peak_speed_rpm, last_up) << rate;
    EXPECT_LT(tu.peak_amplitude, last_amp_up) << rate;
    EXPECT_LT(td.peak_speed_rpm, last_down) << rate;
    EXPECT_LT(td.peak_amplitude, last_amp_down) << rate;
    shift_up.push_back(tu.peak_speed_rpm - steady_rpm);
    shift_down.push_back(steady_rpm - td.peak_speed_rpm);
    amp_up.push_back(tu.peak_amplitude);
    amp_down.push_back(td.peak_amplitude);
    last_up = tu.peak_speed_rpm;
    last_amp_up = tu.peak_amplitude;
    last_down = td.peak_speed_rpm;
    last_amp_down = td.peak_amplitude;
  }
  // rate -> 0: the shift shrinks at least like sqrt(rate) (four times slower: at most half the
  // shift), and the slowest passage (eta = 1e-4) is within kSlowPassageTolerance of the steady
  // peak in speed and amplitude.
  EXPECT_LT(shift_up[0], 0.5 * shift_up[1]);
  EXPECT_LT(shift_down[0], 0.5 * shift_down[1]);
  EXPECT_LT(shift_up[0] / steady_rpm, kSlowPassageTolerance);
  EXPECT_LT(shift_down[0] / steady_rpm, kSlowPassageTolerance);
  EXPECT_LT(std::fabs(amp_up[0] / a_peak - 1), kSlowPassageTolerance);
  EXPECT_LT(std::fabs(amp_down[0] / a_peak - 1), kSlowPassageTolerance);
}

TEST(Runup, RejectsBadOptionsNamingThem) {
  auto model = compile_or_throw(jeffcott(kMass, kStiffness, damping(), kUnbalance));
  auto message = [&](RunupOptions o) {
    try {
      check_runup_options(*model, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RunupOptions o = options(0.5, 1.5, 1000.0);
  EXPECT_EQ(message(o), "");
  RunupOptions wrong_sign = o;
  wrong_sign.rate_rpm_per_s = -1000.0;
  EXPECT_EQ(message(wrong_sign).rfind("rate_rpm_per_s:", 0), 0u);
  RunupOptions off_bin = o;
  off_bin.orders = {1.0, 0.3};
  EXPECT_EQ(message(off_bin).rfind("orders/1:", 0), 0u);
  RunupOptions unknown = o;
  unknown.elements = {"nope"};
  EXPECT_EQ(message(unknown).rfind("elements/0:", 0), 0u);
  RunupOptions fixed = o;
  fixed.elements = {"bearing_a"};
  EXPECT_EQ(message(fixed).rfind("elements/0:", 0), 0u);
}

}  // namespace
}  // namespace rotordem::core
