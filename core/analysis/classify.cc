#include "core/analysis/classify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rotordem::core::analysis {
namespace {

// Short numbers for notes: 3 significant digits.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

void fill_period_evidence(const PeriodResult& pr, Evidence& ev) {
  ev.period_candidate = pr.period > 0 ? pr.period : pr.best_period;
  ev.period_mismatch = pr.period > 0 ? pr.mismatch : pr.best_mismatch;
  ev.period_tolerance = pr.tolerance;
  ev.transient = pr.contraction.detected;
  if (pr.contraction.detected) {
    ev.contraction_rate = pr.contraction.rate;
    ev.revolutions_to_converge = pr.contraction.iterations_to_tolerance;
  }
  if (pr.clusters.status == Status::ok) {
    ev.num_clusters = pr.clusters.num_clusters;
    ev.cluster_spread = pr.clusters.max_spread;
    ev.cluster_radius = pr.clusters.radius;
    ev.cluster_period = pr.clusters.visit_period;
  }
  if (pr.winding.status == Status::ok) {
    ev.rotation_number = pr.winding.rotation_number;
    ev.rotation_fraction = pr.winding.fraction;
    ev.on_closed_curve = pr.winding.on_closed_curve;
    ev.curve_roughness = pr.winding.roughness;
  }
}

void fill_lyapunov_evidence(const ClassifyInputs& inputs, Evidence& ev) {
  if (!inputs.lyapunov) return;
  const LyapunovResult& l = *inputs.lyapunov;
  if (l.status != Status::ok) {
    ev.notes.push_back("LLE not used: " + l.reason);
    return;
  }
  ev.lle = l.exponent;
  ev.lle_spread = l.spread;
  ev.lle_standard_error = l.standard_error;
  if (std::abs(l.exponent) <= kLleSignificance * l.standard_error) {
    ev.notes.push_back("LLE " + num(l.exponent) + " /rev is within " + num(kLleSignificance) +
                       " standard errors (" + num(l.standard_error) +
                       ") of 0: its sign is not resolved, average longer");
  }
}

void fill_zero_one_evidence(const PointsView& points, const ClassifyOptions& options,
                            Evidence& ev) {
  if (!options.zero_one) return;
  if (options.zero_one_column < 0 || options.zero_one_column >= points.cols()) {
    ev.notes.push_back("0-1 test skipped: zero_one_column out of range");
    return;
  }
  const Eigen::VectorXd phi = points.col(options.zero_one_column);
  const ZeroOneResult z =
      zero_one_test(std::span<const double>(phi.data(), static_cast<std::size_t>(phi.size())),
                    options.zero_one_options);
  if (z.status != Status::ok) {
    ev.notes.push_back("0-1 test not run: " + z.reason);
    return;
  }
  ev.k = z.k;
  if (!z.reason.empty()) ev.notes.push_back("0-1 test: " + z.reason);
}

void fill_spectrum_evidence(const ClassifyInputs& inputs, const ClassifyOptions& options,
                            Evidence& ev) {
  const OrbitSignal& o = inputs.orbit;
  if (o.values.empty()) return;
  const SpectrumSummary s = summarise_spectrum(o.values, o.sample_interval, o.running_frequency,
                                               options.spectrum, options.peaks);
  if (s.status != Status::ok) {
    ev.notes.push_back("spectrum not computed: " + s.reason);
    return;
  }
  ev.components = s.peaks;
  if (!s.peaks.empty()) ev.broadband_floor_db = s.floor_db;
}

// Step 2: a P-n that passed the test and the guard.
void decide_periodic(const PeriodResult& pr, Classification& out) {
  Evidence& ev = out.evidence;
  const int n = pr.period;
  out.regime = period_regime(n);
  out.period = n;
  out.confidence = 1.0;
  if (!pr.clusters.periodic || pr.clusters.visit_period != n) {
    out.confidence -= 0.1;
    ev.notes.push_back("clustering disagrees: " + std::to_string(pr.clusters.num_clusters) +
                       " clusters, visit period " + std::to_string(pr.clusters.visit_period) +
                       ", spread " + num(pr.clusters.max_spread) + " (r_c " +
                       num(pr.clusters.radius) + ")");
  }
  if (pr.contraction.detected) {
    out.confidence -= 0.05;
    ev.notes.push_back("residual of P-" + std::to_string(n) + " still contracting at " +
                       num(pr.contraction.rate) + " per revolution (within tolerance)");
  }
  if (n >= 3) {
    if (!ev.lle) {
      out.confidence -= 0.1;
      ev.notes.push_back(
          "no LLE to rule out a slowly decaying oscillatory transient "
          "(physics.md §5.1 pitfall i)");
    } else if (*ev.lle >= kPeriodicLle) {
      out.confidence -= 0.3;
      ev.notes.push_back("LLE " + num(*ev.lle) + " /rev is not below " + num(kPeriodicLle) +
                         ": a decaying transient near a Neimark-Sacker point can mimic P-" +
                         std::to_string(n) + "; lengthen the window");
    }
  }
  if (n >= kHighPeriod && ev.rotation_number) {
    ev.notes.push_back("high period: likely frequency locking on a torus, rotation number " +
                       num(*ev.rotation_number) + " ~ " + std::to_string(ev.rotation_fraction.p) +
                       "/" + std::to_string(ev.rotation_fraction.q));
  }
  if (ev.k && *ev.k > kChaosK) {
    out.confidence -= 0.2;
    ev.notes.push_back("0-1 K = " + num(*ev.k) + " contradicts the period");
  }
  if (ev.num_points < kRecommendedPointsPerPeriod * n) {
    out.confidence -= 0.1;
    ev.notes.push_back("window of " + std::to_string(ev.num_points) +
                       " points is shorter than the recommended " +
                       std::to_string(kRecommendedPointsPerPeriod) + " n");
  }
  out.confidence = std::max(out.confidence, 0.1);
}

// Step 2, transient branch: report the limit period the data contract to.
void decide_converging(const PeriodResult& pr, Classification& out) {
  Evidence& ev = out.evidence;
  const Contraction& c = pr.contraction;
  out.regime = period_regime(pr.period);
  out.period = pr.period;
  out.confidence = c.rate > 0.99 ? 0.5 : 0.6;
  std::string note = "not converged: the P-" + std::to_string(pr.period) +
                     " residual contracts at " + num(c.rate) + " per revolution";
  if (c.iterations_to_tolerance > 0.0) {
    note += ", about " + num(c.iterations_to_tolerance) + " more revolutions to reach tolerance";
  } else {
    note += " and reaches tolerance inside the window: discard its first part";
  }
  ev.notes.push_back(note);
  int passing = 0;
  for (std::size_t i = 0; i < pr.mismatches.size() && passing == 0; ++i) {
    if (pr.mismatches[i] < pr.tolerance) passing = static_cast<int>(i) + 1;
  }
  if (passing > 0) {
    ev.notes.push_back("P-" + std::to_string(passing) +
                       " passes the tolerance only because the "
                       "transient is slow (multiplier near -1 for a flip): not reported");
  }
}

// Step 4: chaos vs quasi-periodic from K, LLE, curve and spectrum.
void decide_aperiodic(Classification& out) {
  Evidence& ev = out.evidence;
  const bool resolved_lle =
      ev.lle && std::abs(*ev.lle) > kLleSignificance * ev.lle_standard_error.value_or(0.0);
  const bool floor_high = ev.broadband_floor_db && *ev.broadband_floor_db > kBroadbandFloorDb;

  if (ev.k && ev.lle && *ev.k > kChaosK && *ev.lle > kChaosLle) {
    out.regime = kRegimeChaotic;
    out.confidence = resolved_lle ? 0.9 : 0.8;
    if (*ev.lle > kStrongChaosLle && (!ev.on_closed_curve || !*ev.on_closed_curve)) {
      out.confidence = std::min(1.0, out.confidence + 0.1);
    }
    if (ev.broadband_floor_db && !floor_high) {
      ev.notes.push_back("broadband floor " + num(*ev.broadband_floor_db) + " dB is low for chaos");
    }
    return;
  }
  if (ev.k && ev.lle && *ev.k < kRegularK && std::abs(*ev.lle) < kQuasiPeriodicLle &&
      ev.on_closed_curve && *ev.on_closed_curve) {
    out.regime = kRegimeQuasiPeriodic;
    out.confidence = 0.9;
    const bool incommensurate_line =
        std::any_of(ev.components.begin(), ev.components.end(),
                    [](const SpectralPeak& p) { return !p.label.empty() && !p.on_fraction; });
    if (incommensurate_line && !floor_high) out.confidence = 1.0;
    return;
  }

  // Undecided band or missing evidence: weighted vote, + for chaos, - for regular.
  double score = 0.0, weight = 0.0;
  if (ev.k) {
    const double vote = std::clamp((*ev.k - 0.5) / 0.3, -1.0, 1.0);
    score += vote;
    weight += 1.0;
    if (*ev.k >= kRegularK && *ev.k <= kChaosK) {
      ev.notes.push_back("0-1 K = " + num(*ev.k) + " in the undecided band [" + num(kRegularK) +
                         ", " + num(kChaosK) + "]: lengthen N");
    }
  }
  if (ev.lle) {
    const double l = *ev.lle;
    const double vote = l > kStrongChaosLle       ? 1.0
                        : l > kChaosLle           ? 0.5
                        : l >= -kQuasiPeriodicLle ? -0.5
                                                  : -1.0;
    const double w = resolved_lle ? 1.0 : 0.5;
    score += w * vote;
    weight += w;
    if (l < kPeriodicLle) {
      ev.notes.push_back("LLE " + num(l) + " /rev < " + num(kPeriodicLle) +
                         ": periodic with a period above max_period, or not converged; "
                         "lengthen the window");
    }
  }
  if (ev.on_closed_curve) {
    score += *ev.on_closed_curve ? -0.5 : 0.25;
    weight += *ev.on_closed_curve ? 0.5 : 0.25;
  }
  if (ev.broadband_floor_db) {
    score += floor_high ? 0.5 : -0.25;
    weight += floor_high ? 0.5 : 0.25;
  }
  if (weight == 0.0) {
    fail(out, Status::insufficient_data,
         "no period found and no chaos/quasi-periodic evidence (need >= " +
             std::to_string(kZeroOneMinSamples) + " points for the 0-1 test, or an LLE)");
    out.regime.clear();
    return;
  }
  const double mean_vote = score / weight;
  out.regime = mean_vote > 0.0 ? kRegimeChaotic : kRegimeQuasiPeriodic;
  out.confidence = std::min(kUndecidedMaxConfidence, 0.5 + 0.5 * std::abs(mean_vote));
  std::string note =
      "undecided band (physics.md §5.2(d) rule not met): weighted vote " + num(mean_vote) + " from";
  if (ev.k) note += " K = " + num(*ev.k);
  if (ev.lle) note += ", LLE = " + num(*ev.lle) + " /rev";
  if (ev.on_closed_curve) note += *ev.on_closed_curve ? ", on a closed curve" : ", not on a curve";
  if (ev.broadband_floor_db) note += ", floor " + num(*ev.broadband_floor_db) + " dB";
  if (!ev.k || !ev.lle)
    note += " (missing: " + std::string(!ev.k ? "K " : "") + (!ev.lle ? "LLE" : "") + ")";
  ev.notes.push_back(note);
}

}  // namespace

std::string period_regime(int n) { return "period-" + std::to_string(n); }

Classification classify(const PointsView& poincare, const ClassifyInputs& inputs,
                        const ClassifyOptions& options) {
  Classification out;
  Evidence& ev = out.evidence;
  ev.num_points = static_cast<int>(poincare.rows());

  if (inputs.diverged || !all_finite(poincare)) {
    out.status = Status::ok;
    out.regime = kRegimeDiverged;
    out.confidence = 1.0;
    ev.notes.push_back(inputs.diverged ? "run diverged: " + inputs.divergence_reason
                                       : std::string(kNonFinitePoints));
    return out;
  }

  const PeriodResult pr = detect_period(poincare, options.period);
  if (pr.status != Status::ok) {
    return fail(out, pr.status, pr.reason);
  }
  fill_period_evidence(pr, ev);
  fill_lyapunov_evidence(inputs, ev);
  fill_zero_one_evidence(poincare, options, ev);
  fill_spectrum_evidence(inputs, options, ev);
  out.status = Status::ok;

  switch (pr.verdict) {
    case PeriodVerdict::periodic:
      decide_periodic(pr, out);
      return out;
    case PeriodVerdict::not_converged:
      decide_converging(pr, out);
      return out;
    case PeriodVerdict::not_periodic:
      break;
  }

  const ClusterResult& c = pr.clusters;
  const bool chaos_evidence = (ev.k && *ev.k > kChaosK) || (ev.lle && *ev.lle > kChaosLle);
  if (c.status == Status::ok && c.periodic && !chaos_evidence) {
    out.regime = period_regime(c.visit_period);
    out.period = c.visit_period;
    out.confidence = 0.7;
    ev.notes.push_back("P-" + std::to_string(c.visit_period) + " from clustering only: mismatch " +
                       num(pr.best_mismatch) + " exceeds the tolerance " + num(pr.tolerance) +
                       " (noisy data? confirm with dt/2)");
    return out;
  }
  ev.notes.push_back("no period up to " + std::to_string(pr.num_tested) + " (best P-" +
                     std::to_string(pr.best_period) + ", mismatch " + num(pr.best_mismatch) + ")");
  decide_aperiodic(out);
  return out;
}

}  // namespace rotordem::core::analysis
