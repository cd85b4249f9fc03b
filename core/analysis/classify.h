// Regime decision for one speed: period-N, quasi-periodic, chaotic or diverged, with evidence.
//
// Method (docs/physics.md §5.2(d)):
//   1. diverged run or non-finite Poincare points -> "diverged".
//   2. Period-n test with the transient guard (poincare.h): periodic -> "period-n"; a residual
//      still contracting towards Period-m -> "period-m" with reduced confidence and a note
//      (the limit the data converge to, never the false P-2n of a flip). Checks on a P-n:
//      clustering agrees; for n >= 3 the LLE is below kPeriodicLle (pitfall (i): a decaying
//      oscillatory transient near a Neimark-Sacker point mimics P3, P4...); for n >= kHighPeriod
//      the rotation number is noted (pitfall (iii): locking on a torus).
//   3. No period: single-linkage clustering as a noise-tolerant second opinion ("period-n" at
//      lower confidence when it alone finds n tight clusters visited periodically).
//   4. Else the 0-1 K (on one Poincare coordinate), the LLE per revolution and the spectrum:
//        chaotic        if K > kChaosK and LLE > kChaosLle;
//        quasi-periodic if K < kRegularK, |LLE| < kQuasiPeriodicLle and the Poincare points lie
//                       on a closed curve.
//      Otherwise (the undecided band, or missing evidence) every indicator votes, weighted:
//      K (weight 1, vote clamp((K - 0.5) / 0.3, -1, 1)), LLE (1, halved when its sign is not
//      resolved), closed curve (0.5 for, 0.25 against), broadband floor (0.5 for chaos, 0.25
//      against); the sign of the weighted mean picks the regime and its size the confidence,
//      capped at kUndecidedMaxConfidence, with a note per conflicting indicator.
//
// Confidence is a heuristic in [0, 1], not a probability: 1 for a clean decision, about 0.9 when
// the docs/physics.md rule holds with all evidence, <= 0.75 in the undecided band.
//
// Units: the LLE is per Poincare iterate (per revolution); points are nondimensional.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/analysis/common.h"
#include "core/analysis/fraction.h"
#include "core/analysis/lyapunov.h"
#include "core/analysis/poincare.h"
#include "core/analysis/spectrum.h"
#include "core/analysis/zero_one.h"

namespace rotordem::core::analysis {

// docs/physics.md §5.2(b),(d): K above this is chaos.
inline constexpr double kChaosK = 0.8;
// docs/physics.md §5.2(b),(d): K below this is regular (periodic or quasi-periodic).
inline constexpr double kRegularK = 0.2;
// docs/physics.md §5.2(d): chaos needs LLE > 1e-3 per revolution together with K > kChaosK.
inline constexpr double kChaosLle = 1e-3;
// docs/physics.md §5.2(a): LLE > 1e-2 per revolution is chaos on its own (observed 0.05-0.45).
inline constexpr double kStrongChaosLle = 1e-2;
// docs/physics.md §5.2(a),(d): a torus has |LLE| < 2-3e-3 per revolution at 1000 revolutions.
inline constexpr double kQuasiPeriodicLle = 2.5e-3;
// docs/physics.md §5.1(i), §5.2(a): a periodic attractor has LLE < -0.01 per revolution.
inline constexpr double kPeriodicLle = -1e-2;
// docs/physics.md §5.1(iii): P-n with n >= 9 is usually frequency locking on a torus.
inline constexpr int kHighPeriod = 9;
// docs/physics.md §5.1: the Period-n window should hold >= 64 n points; fewer is noted.
inline constexpr int kRecommendedPointsPerPeriod = 64;
// Broadband floor within 80 dB of the strongest line is chaos-like: the Ueda-Duffing chaos sits
// near -55 dB, clean periodic and two-frequency signals far below -150 dB (tests/analysis).
inline constexpr double kBroadbandFloorDb = -80.0;
// The sign of an LLE is trusted when |LLE| exceeds this many standard errors.
inline constexpr double kLleSignificance = 2.0;
// In the undecided band the confidence never exceeds this.
inline constexpr double kUndecidedMaxConfidence = 0.75;

struct ClassifyOptions {
  PeriodOptions period;
  bool zero_one = true;     // run the 0-1 test (needs >= kZeroOneMinSamples points)
  int zero_one_column = 0;  // Poincare coordinate used as the 0-1 observable
  ZeroOneOptions zero_one_options;
  SpectrumOptions spectrum;
  PeakOptions peaks;  // running_frequency is taken from OrbitSignal
};

// A uniformly sampled observable of the orbit (e.g. x(t) of the observed element, >= 8
// samples per revolution over >= 512 revolutions, docs/physics.md §5.2(c)).
struct OrbitSignal {
  std::span<const double> values;  // empty: no spectrum
  double sample_interval = 0.0;    // [s]
  double running_frequency = 0.0;  // [Hz] rotation frequency omega / (2 pi)
};

struct ClassifyInputs {
  std::optional<LyapunovResult> lyapunov;  // exponent per revolution (interval = 1 rev)
  OrbitSignal orbit;
  bool diverged = false;  // the run itself diverged (RunStatus::diverged)
  std::string divergence_reason;
};

struct Evidence {
  int num_points = 0;
  // Period-n test (poincare.h).
  int period_candidate = 0;      // passing n, converging m, or the best n when none
  double period_mismatch = 0.0;  // max_k ||P_{k+n} - P_k||_inf for period_candidate
  double period_tolerance = 0.0;
  bool transient = false;                // a residual is still contracting
  double contraction_rate = 0.0;         // its rate per revolution (0 = none)
  double revolutions_to_converge = 0.0;  // extrapolated, when transient
  // Clustering.
  int num_clusters = 0;
  double cluster_spread = 0.0;
  double cluster_radius = 0.0;
  int cluster_period = 0;  // visit period (0 = none)
  // Winding in the Poincare plane.
  std::optional<double> rotation_number;  // [0, 1) turns per revolution
  Fraction rotation_fraction;
  std::optional<bool> on_closed_curve;
  double curve_roughness = 0.0;
  // Largest Lyapunov exponent [1/rev].
  std::optional<double> lle;
  std::optional<double> lle_spread;          // std of block means
  std::optional<double> lle_standard_error;  // spread / sqrt(blocks)
  // 0-1 test.
  std::optional<double> k;
  // Spectrum of the orbit signal.
  std::vector<SpectralPeak> components;  // strongest first, as fractions of running speed
  std::optional<double> broadband_floor_db;
  std::vector<std::string> notes;
};

struct Classification {
  Status status = Status::insufficient_data;  // ok also for "diverged"
  std::string reason;
  std::string regime;       // "period-N", "quasi-periodic", "chaotic", "diverged"; "" if !ok
  int period = 0;           // N for period-N
  double confidence = 0.0;  // [0, 1]
  Evidence evidence;
};

// "period-5" for n = 5.
std::string period_regime(int n);

inline constexpr const char* kRegimeQuasiPeriodic = "quasi-periodic";
inline constexpr const char* kRegimeChaotic = "chaotic";
inline constexpr const char* kRegimeDiverged = "diverged";

Classification classify(const PointsView& poincare, const ClassifyInputs& inputs = {},
                        const ClassifyOptions& options = {});

}  // namespace rotordem::core::analysis
