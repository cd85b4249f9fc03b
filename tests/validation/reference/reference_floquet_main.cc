// reference_floquet: prints, as one JSON object, the independent rigid-rotor reference results
// for the Adiletta rig (rig data, static equilibria, balanced Hopf threshold, every stability
// change of the P1 orbit found by shooting, and the long-run regime at the test speeds).
//
// Usage: reference_floquet [--reading A|B] [--from RPM --to RPM --step RPM]
//                          [--steps-per-rev N] [--no-regimes] [--no-sweep] [--with-points]
//                          [--regime-speeds RPM,RPM,...] [--transient-revs N] [--record-revs N]
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "reference/floquet.h"
#include "reference/regime.h"
#include "reference/rigid_rotor.h"

namespace {

using nlohmann::ordered_json;
using namespace rotordem::reference;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
const std::vector<double> kStaticSpeedsRpm = {1000, 2000, 3000, 4000, 5000, 6000, 8000};
const std::vector<double> kDefaultRegimeSpeedsRpm = {3000, 4600, 5000, 5400, 6000, 6083, 8000};
// The doubled orbit is sought this far above the parent's period doubling [rpm].
constexpr double kBranchSwitchOffsetRpm = 5.0;
// P1 and at most this many doubled branches (P2, P4) are followed.
constexpr int kMaxBranches = 3;

struct Arguments {
  char reading = 'A';
  SweepOptions sweep;
  RegimeOptions regime;
  std::vector<double> regime_speeds_rpm = kDefaultRegimeSpeedsRpm;
  bool regimes = true;
  bool run_sweep = true;
  bool with_points = false;
};

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "reference_floquet: " << message << "\n"
            << "usage: reference_floquet [--reading A|B] [--from RPM --to RPM --step RPM]\n"
            << "       [--steps-per-rev N] [--no-regimes] [--no-sweep] [--with-points]\n"
            << "       [--regime-speeds RPM,RPM,...] [--transient-revs N] [--record-revs N]\n";
  std::exit(2);
}

double parse_double(const std::string& flag, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v)) usage("bad number for " + flag);
  return v;
}

int parse_int(const std::string& flag, const char* text) {
  const double v = parse_double(flag, text);
  if (v < 1 || v != std::floor(v) || v > 1e7) usage("bad count for " + flag);
  return static_cast<int>(v);
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage("missing value for " + flag);
      return argv[++i];
    };
    if (flag == "--reading") {
      const std::string r = value();
      if (r != "A" && r != "B") usage("--reading must be A or B");
      a.reading = r[0];
    } else if (flag == "--from") {
      a.sweep.from_rpm = parse_double(flag, value());
    } else if (flag == "--to") {
      a.sweep.to_rpm = parse_double(flag, value());
    } else if (flag == "--step") {
      a.sweep.step_rpm = parse_double(flag, value());
    } else if (flag == "--steps-per-rev") {
      a.sweep.shooting.steps_per_rev = parse_int(flag, value());
    } else if (flag == "--transient-revs") {
      a.regime.transient_revs = parse_int(flag, value());
    } else if (flag == "--record-revs") {
      a.regime.record_revs = parse_int(flag, value());
    } else if (flag == "--regime-speeds") {
      a.regime_speeds_rpm.clear();
      std::stringstream list(value());
      std::string item;
      while (std::getline(list, item, ','))
        a.regime_speeds_rpm.push_back(parse_double(flag, item.c_str()));
    } else if (flag == "--no-regimes") {
      a.regimes = false;
    } else if (flag == "--no-sweep") {
      a.run_sweep = false;
    } else if (flag == "--with-points") {
      a.with_points = true;
    } else {
      usage("unknown option " + flag);
    }
  }
  if (!(a.sweep.from_rpm > 0.0 && a.sweep.to_rpm > a.sweep.from_rpm && a.sweep.step_rpm > 0.0)) {
    usage("need 0 < --from < --to and --step > 0");
  }
  a.regime.steps_per_rev = a.sweep.shooting.steps_per_rev;
  return a;
}

ordered_json multipliers_json(const Multipliers& mu) {
  ordered_json out = ordered_json::array();
  for (const std::complex<double>& m : mu) {
    out.push_back({{"re", m.real()}, {"im", m.imag()}, {"abs", std::abs(m)}});
  }
  return out;
}

ordered_json state_json(const State4& z) {
  return {{"x_over_c", z[0]},
          {"y_over_c", z[1]},
          {"xdot_over_c_omega", z[2]},
          {"ydot_over_c_omega", z[3]}};
}

ordered_json rig_json(const RigParameters& rig) {
  return {{"rotor_mass_kg", rig.rotor_mass},
          {"bearing_mass_kg", bearing_mass(rig)},
          {"journal_radius_m", rig.journal_radius},
          {"bearing_length_m", rig.bearing_length},
          {"length_to_diameter", rig.bearing_length / (2.0 * rig.journal_radius)},
          {"radial_clearance_m", rig.radial_clearance},
          {"oil_viscosity_pa_s", rig.oil_viscosity},
          {"unbalance_mass_kg", rig.unbalance_mass},
          {"unbalance_radius_m", rig.unbalance_radius},
          {"unbalance_eccentricity_m", unbalance_eccentricity(rig)},
          {"gravity_m_per_s2", rig.gravity},
          {"dimensionless_unbalance_rho", dimensionless_unbalance(rig)},
          {"rig_constant_sigma", rig_constant(rig)},
          {"omega_bar_per_rpm", stability_parameter(rig, rpm_to_rad_per_s(1.0))}};
}

// Intervals of the sweep range where the orbit is stable, from the located changes.
ordered_json stable_intervals(const SweepResult& sweep, double to_rpm) {
  ordered_json out = ordered_json::array();
  if (sweep.points.empty()) return out;
  bool stable = sweep.points.front().orbit.num_unstable() == 0;
  double start = sweep.points.front().speed_rpm;
  for (const StabilityChange& c : sweep.changes) {
    if (stable && !c.stable_above) {
      out.push_back({start, c.speed_rpm});
      stable = false;
    } else if (!stable && c.stable_above) {
      start = c.speed_rpm;
      stable = true;
    }
  }
  const bool ended = sweep.branch_ended || sweep.merged_into_p1;
  if (stable) out.push_back({start, ended ? sweep.branch_end_rpm : to_rpm});
  return out;
}

ordered_json nullable(bool present, double value) {
  return present ? ordered_json(value) : ordered_json();
}

// The P1 branch followed by the branches born at successive first period doublings.
std::vector<SweepResult> doubling_cascade(const RigParameters& rig, const SweepOptions& opt,
                                          int max_branches) {
  std::vector<SweepResult> branches{sweep_period1(rig, opt)};
  while (static_cast<int>(branches.size()) < max_branches) {
    const SweepResult& parent = branches.back();
    const StabilityChange* pd = first_period_doubling(parent);
    if (pd == nullptr) break;
    const SweepPoint start =
        period_doubled_orbit(rig, *pd, parent.period_revs, kBranchSwitchOffsetRpm, opt.shooting);
    if (!start.orbit.converged) break;
    SweepOptions child = opt;
    child.shooting.period_revs = 2 * parent.period_revs;
    branches.push_back(sweep_orbit(rig, start, child));
  }
  return branches;
}

ordered_json branch_json(const SweepResult& sweep, const SweepResult* refined,
                         const Arguments& args) {
  ordered_json changes = ordered_json::array();
  for (std::size_t i = 0; i < sweep.changes.size(); ++i) {
    const StabilityChange& c = sweep.changes[i];
    ordered_json j = {{"type", to_string(c.type)},
                      {"stability_lost", c.stability_lost},
                      {"speed_rpm", c.speed_rpm},
                      {"bisection_bracket_rpm", c.bracket_rpm}};
    if (refined != nullptr && i < refined->changes.size() && refined->changes[i].type == c.type) {
      j["speed_rpm_at_refined_steps"] = refined->changes[i].speed_rpm;
      j["relative_difference_refined"] =
          std::abs(refined->changes[i].speed_rpm - c.speed_rpm) / c.speed_rpm;
    }
    j["num_unstable_below"] = c.num_unstable_below;
    j["num_unstable_above"] = c.num_unstable_above;
    j["stable_below"] = c.stable_below;
    j["stable_above"] = c.stable_above;
    j["multipliers"] = multipliers_json(c.multipliers);
    j["state_at_zero_phase"] = state_json(c.state);
    changes.push_back(j);
  }
  const bool ended = sweep.branch_ended || sweep.merged_into_p1;
  ordered_json out = {
      {"period_revs", sweep.period_revs},
      {"start_rpm",
       sweep.points.empty() ? ordered_json() : ordered_json(sweep.points[0].speed_rpm)},
      {"stable_at_start", !sweep.points.empty() && sweep.points.front().orbit.num_unstable() == 0},
      {"branch_ended", sweep.branch_ended},
      {"merged_into_p1", sweep.merged_into_p1},
      {"branch_end_rpm", nullable(ended, sweep.branch_end_rpm)},
      {"ends_at_fold", sweep.ends_at_fold},
      {"fold_rpm", nullable(sweep.ends_at_fold, sweep.fold_rpm)},
      {"stable_intervals_rpm", stable_intervals(sweep, args.sweep.to_rpm)},
      {"num_changes_at_refined_steps",
       refined != nullptr ? ordered_json(refined->changes.size()) : ordered_json()}};
  const StabilityChange* pd = first_period_doubling(sweep);
  out["period_doubling_rpm"] = nullable(pd != nullptr, pd != nullptr ? pd->speed_rpm : 0.0);
  out["stability_changes"] = changes;
  if (args.with_points) {
    ordered_json points = ordered_json::array();
    for (const SweepPoint& p : sweep.points) {
      points.push_back({{"speed_rpm", p.speed_rpm},
                        {"spectral_radius", p.orbit.spectral_radius()},
                        {"num_unstable", p.orbit.num_unstable()},
                        {"max_eccentricity", p.orbit.max_eccentricity},
                        {"state_at_zero_phase", state_json(p.orbit.state)},
                        {"multipliers", multipliers_json(p.orbit.multipliers)}});
    }
    out["points"] = points;
  }
  return out;
}

ordered_json sweep_json(const RigParameters& rig, const Arguments& args) {
  const std::vector<SweepResult> branches = doubling_cascade(rig, args.sweep, kMaxBranches);
  SweepOptions refined_opt = args.sweep;
  refined_opt.shooting.steps_per_rev = 2 * args.sweep.shooting.steps_per_rev;
  const std::vector<SweepResult> refined = doubling_cascade(rig, refined_opt, kMaxBranches);

  const SweepResult& p1 = branches.front();
  const StabilityChange* pd = first_period_doubling(p1);
  const StabilityChange* pd_refined = first_period_doubling(refined.front());
  // First regain of stability after the first loss, and the next loss after that regain.
  const StabilityChange* regain = nullptr;
  const StabilityChange* lost_again = nullptr;
  bool lost = false;
  for (const StabilityChange& c : p1.changes) {
    if (!lost && c.stable_below && !c.stable_above) {
      lost = true;
    } else if (lost && regain == nullptr && c.stable_above) {
      regain = &c;
    } else if (regain != nullptr && c.stable_below && !c.stable_above) {
      lost_again = &c;
      break;
    }
  }
  ordered_json out = {
      {"from_rpm", args.sweep.from_rpm},
      {"to_rpm", args.sweep.to_rpm},
      {"step_rpm", args.sweep.step_rpm},
      {"steps_per_rev", args.sweep.shooting.steps_per_rev},
      {"refined_steps_per_rev", refined_opt.shooting.steps_per_rev},
      {"period_doubling_rpm", nullable(pd != nullptr, pd != nullptr ? pd->speed_rpm : 0.0)},
      {"period_doubling_rpm_at_refined_steps",
       nullable(pd_refined != nullptr, pd_refined != nullptr ? pd_refined->speed_rpm : 0.0)},
      {"period_doubling_multipliers",
       pd != nullptr ? multipliers_json(pd->multipliers) : ordered_json()},
      {"p1_regains_stability_rpm",
       nullable(regain != nullptr, regain != nullptr ? regain->speed_rpm : 0.0)},
      {"p1_loses_stability_again_rpm",
       nullable(lost_again != nullptr, lost_again != nullptr ? lost_again->speed_rpm : 0.0)},
      {"p1_stable_intervals_rpm", stable_intervals(p1, args.sweep.to_rpm)}};
  ordered_json list = ordered_json::array();
  for (std::size_t i = 0; i < branches.size(); ++i) {
    const SweepResult* r = i < refined.size() && refined[i].period_revs == branches[i].period_revs
                               ? &refined[i]
                               : nullptr;
    list.push_back(branch_json(branches[i], r, args));
  }
  out["branches"] = list;
  return out;
}

ordered_json regimes_json(const RigParameters& rig, const Arguments& args) {
  ordered_json out = ordered_json::array();
  for (const double rpm : args.regime_speeds_rpm) {
    const RegimeResult r = classify_regime(rig, rpm, args.regime);
    ordered_json j = {{"speed_rpm", rpm},
                      {"regime", to_string(r.regime)},
                      {"period", r.period},
                      {"best_period", r.best_period},
                      {"period_defect", r.period_defect},
                      {"lyapunov_per_rev", r.lyapunov_per_rev},
                      {"num_distinct_points", r.num_distinct_points},
                      {"max_eccentricity", r.max_eccentricity}};
    if (r.regime == Regime::periodic) {
      ordered_json pts = ordered_json::array();
      for (int k = 0; k < r.period; ++k) pts.push_back(state_json(r.section[k]));
      j["poincare_points"] = pts;
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const Arguments args = parse(argc, argv);
  const RigParameters rig = args.reading == 'A' ? adiletta_reading_a() : adiletta_reading_b();

  ordered_json out;
  out["model"] =
      "rigid symmetric rotor, cylindrical whirl, Capone pi-film short bearings, classic RK4";
  out["reading"] = std::string(1, args.reading);
  out["units"] =
      "SI unless in the key; states in units of C (position) and C*omega (velocity); "
      "Poincare section at unbalance phase 0 (unbalance along +x, CCW, gravity -y)";
  out["rig"] = rig_json(rig);

  ordered_json statics = ordered_json::array();
  for (const double rpm : kStaticSpeedsRpm) {
    const StaticEquilibrium eq = static_equilibrium(rig, rpm_to_rad_per_s(rpm));
    statics.push_back({{"speed_rpm", rpm},
                       {"eccentricity", eq.eccentricity},
                       {"attitude_angle_deg", eq.attitude_angle * kRadToDeg},
                       {"x_over_c", eq.position.x()},
                       {"y_over_c", eq.position.y()},
                       {"load_ratio_w_over_sigma_f", eq.load_ratio}});
  }
  out["static_equilibrium"] = statics;

  const HopfThreshold hopf = balanced_hopf_threshold(rig);
  out["balanced_hopf"] = {
      {"found", hopf.found},
      {"threshold_rpm", hopf.found ? ordered_json(hopf.speed_rpm) : ordered_json()},
      {"omega_bar", hopf.found ? ordered_json(hopf.omega_bar) : ordered_json()},
      {"static_eccentricity", hopf.found ? ordered_json(hopf.eccentricity) : ordered_json()},
      {"whirl_ratio", hopf.found ? ordered_json(hopf.whirl_ratio) : ordered_json()}};

  if (args.run_sweep) out["period1_sweep"] = sweep_json(rig, args);
  if (args.regimes) {
    out["regime_settings"] = {
        {"steps_per_rev", args.regime.steps_per_rev},
        {"start", "static equilibrium + kick in x"},
        {"kick_over_c", args.regime.kick},
        {"transient_revs", args.regime.transient_revs},
        {"record_revs", args.regime.record_revs},
        {"period_tolerance", args.regime.period_tolerance},
        {"lyapunov_revs", args.regime.lyapunov_revs},
        {"chaos_lyapunov_per_rev_above", kChaosLyapunovPerRev},
        {"quasi_periodic_abs_lyapunov_per_rev_below", kQuasiPeriodicLyapunovPerRev}};
    out["regimes"] = regimes_json(rig, args);
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}
