// The DEM scene of the Adiletta rig (api/examples/adiletta_rig.json, no rub) against the
// independent reference model of tests/validation/reference (a rigid rotor as one journal per
// bearing with half the mass, Capone forces, RK4, shooting), which shares no code with core/.
//
// Issue requirement: the same period-doubling speed within 0.5 % and the same regime at each
// test speed (tests/validation/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "api/job_json.h"
#include "api/scene_json.h"
#include "core/study/campbell.h"
#include "core/study/continuation.h"
#include "core/study/floquet.h"
#include "core/study/sweep.h"
#include "reference/floquet.h"
#include "reference/regime.h"
#include "reference/rigid_rotor.h"

namespace {

namespace core = rotordem::core;
namespace api = rotordem::api;
namespace ref = rotordem::reference;

// The requirement for the period-doubling speed.
constexpr double kFlipTolerance = 0.005;
// Both models at 400 RK4 steps per revolution (the reference's converged setting).
constexpr int kStepsPerRevolution = 400;

std::string read(const std::string& path) {
  std::ifstream in(std::string(ROTORDEM_SOURCE_DIR) + "/" + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST(DemVsReference, PeriodDoublingSpeedAgreesWithinHalfAPercent) {
  const auto scene = api::load_scene_text(read("api/examples/adiletta_rig.json"));
  ASSERT_TRUE(scene.ok());
  core::FloquetOptions opt;
  opt.integrator = core::IntegratorKind::rk4;
  opt.steps_per_revolution = kStepsPerRevolution;
  const auto dem = core::period_doubling_speed(*scene.model, 3600.0, 4200.0, 50.0, 0.05, opt);
  ASSERT_TRUE(dem.has_value()) << "the DEM Period-1 orbit must flip between 3600 and 4200 rpm";

  ref::SweepOptions so;
  so.from_rpm = 3600.0;
  so.to_rpm = 4200.0;
  so.step_rpm = 50.0;
  so.shooting.steps_per_rev = kStepsPerRevolution;
  const ref::SweepResult sweep = ref::sweep_period1(ref::adiletta_reading_a(), so);
  const ref::StabilityChange* pd = ref::first_period_doubling(sweep);
  ASSERT_NE(pd, nullptr);
  std::cout << "period doubling: DEM " << dem->speed_rpm << " rpm, reference " << pd->speed_rpm
            << " rpm, relative difference " << dem->speed_rpm / pd->speed_rpm - 1 << "\n";
  EXPECT_NEAR(dem->speed_rpm / pd->speed_rpm, 1.0, kFlipTolerance);
  // Below the flip the DEM orbit is stable; above it one multiplier is beyond -1.
  EXPECT_LT(dem->below.max_modulus, 1.0);
  EXPECT_LT(dem->above.most_negative_real, -1.0);
}

// `rotordem continue`'s engine on the rig: the first period doubling on the synchronous branch
// against the reference's shooting and bisection (its bracket 1e-3 rpm). The reference is
// quoted to 0.01 rpm (3825.88, tests/validation/REFERENCE.md); the two models agreed to 5e-8
// relative (0.0002 rpm) by bisection, so the continuation must land within the quoted 0.01.
constexpr double kContinuationFlipToleranceRpm = 0.01;
// The continuation locates to this bracket (its uncertainty bound), below the tolerance above.
constexpr double kContinuationLocateRpm = 1e-3;

TEST(DemVsReference, ContinuationLocatesThePeriodDoublingOfTheReference) {
  const auto scene = api::load_scene_text(read("api/examples/adiletta_rig.json"));
  ASSERT_TRUE(scene.ok());
  core::FloquetOptions opt;
  opt.steps_per_revolution = kStepsPerRevolution;
  const core::FloquetResult start = core::period_one_orbit(*scene.model, 3600.0, opt);
  ASSERT_TRUE(start.converged) << start.reason;
  const core::DemSpeedMap dem = core::dem_speed_map(*scene.model, 1, 3600.0, opt);
  core::ContinuationOptions co;
  co.p_min = 3600.0;
  co.p_max = 4000.0;
  co.parameter_scale = 1000.0;
  co.initial_step = 0.025;
  co.locate_tolerance = kContinuationLocateRpm;
  const core::Branch br = core::continue_branch(dem.map, dem.pack(start.orbit), 3600.0, co);
  ASSERT_TRUE(br.reached_end) << br.stop_reason;
  ASSERT_EQ(br.bifurcations.size(), 1u);
  const core::BifurcationPoint& b = br.bifurcations.front();
  EXPECT_EQ(b.kind, core::BifurcationKind::period_doubling);
  EXPECT_TRUE(b.located) << b.note;

  ref::SweepOptions so;
  so.from_rpm = 3700.0;
  so.to_rpm = 3900.0;
  so.step_rpm = 50.0;
  so.shooting.steps_per_rev = kStepsPerRevolution;
  const ref::SweepResult sweep = ref::sweep_period1(ref::adiletta_reading_a(), so);
  const ref::StabilityChange* pd = ref::first_period_doubling(sweep);
  ASSERT_NE(pd, nullptr);
  std::cout << "continuation: period doubling at " << b.p << " rpm (+- " << b.p_uncertainty
            << "), reference " << pd->speed_rpm << " rpm\n";
  EXPECT_NEAR(b.p, pd->speed_rpm, kContinuationFlipToleranceRpm);
  // The branch is stable below the flip and has one multiplier beyond -1 above it.
  EXPECT_TRUE(br.points.front().stable);
  EXPECT_EQ(br.points.back().num_unstable, 1);
}

// Branch switching at the flip: from the located period doubling of the synchronous branch onto
// the period-2 branch born there (core::switch_at_period_doubling), with no --period 2 restart.
// The reference (tests/validation/REFERENCE.md) has the P2 fold at 5167.95 rpm (quoted to 0.01)
// and P1's second period doubling, where the P2 orbit merges back, at 5118.44 rpm.
constexpr double kReferenceP2FoldRpm = 5167.95;
constexpr double kReferenceSecondFlipRpm = 5118.44;
constexpr double kQuotedPrecisionRpm = 0.01;  // the reference's quoted digits
// The merge is detected at the first branch point whose two P2 points are within half of the
// first switched point's split: a step or two past the flip (steps of a few rpm there).
constexpr double kMergeDetectionRpm = 5.0;

TEST(DemVsReference, BranchSwitchingAtTheFlipReachesTheReferencePeriodTwoFold) {
  const auto scene = api::load_scene_text(read("api/examples/adiletta_rig.json"));
  ASSERT_TRUE(scene.ok());
  core::FloquetOptions opt;
  opt.steps_per_revolution = kStepsPerRevolution;
  const core::FloquetResult start = core::period_one_orbit(*scene.model, 3600.0, opt);
  ASSERT_TRUE(start.converged) << start.reason;
  const core::DemSpeedMap p1 = core::dem_speed_map(*scene.model, 1, 3600.0, opt);
  const core::DemSpeedMap p2 = core::dem_speed_map(*scene.model, 2, 3600.0, opt);
  core::ContinuationOptions co;
  co.p_min = 3600.0;
  co.p_max = 4000.0;
  co.parameter_scale = 1000.0;
  co.initial_step = 0.025;
  co.max_step = 0.2;
  co.locate_tolerance = kQuotedPrecisionRpm;
  const core::Branch br = core::continue_branch(p1.map, p1.pack(start.orbit), 3600.0, co);
  ASSERT_EQ(br.bifurcations.size(), 1u);
  const core::BifurcationPoint& flip = br.bifurcations.front();
  ASSERT_EQ(flip.kind, core::BifurcationKind::period_doubling);

  co.p_max = 5400.0;
  co.max_points = 600;
  const core::Branch sw = core::switch_at_period_doubling(p1.map, p2.map, flip, co);
  ASSERT_GE(sw.points.size(), 3u) << sw.stop_reason;
  // Supercritical: the P2 orbit exists above the flip and is stable there.
  EXPECT_GT(sw.points[1].p, flip.p);
  EXPECT_TRUE(sw.points[2].stable);
  const core::BifurcationPoint* fold = nullptr;
  for (const core::BifurcationPoint& b : sw.bifurcations) {
    if (b.kind == core::BifurcationKind::fold && std::fabs(b.p - kReferenceP2FoldRpm) < 50.0) {
      fold = &b;
    }
  }
  ASSERT_NE(fold, nullptr) << "no fold near 5168 rpm on the switched branch; " << sw.stop_reason;
  std::cout << "switched at " << flip.p << " rpm: " << sw.points.size() << " points, P2 fold at "
            << fold->p << " rpm (+- " << fold->p_uncertainty << "), reference "
            << kReferenceP2FoldRpm << "; " << sw.stop_reason << " (last point "
            << sw.points.back().p << " rpm), " << sw.map_evaluations << " map evaluations\n";
  EXPECT_NEAR(fold->p, kReferenceP2FoldRpm, kQuotedPrecisionRpm);
  // The unstable side of the fold runs back down to P1's second flip, where it merges.
  EXPECT_NE(sw.stop_reason.find("merged"), std::string::npos) << sw.stop_reason;
  EXPECT_NEAR(sw.points.back().p, kReferenceSecondFlipRpm, kMergeDetectionRpm);
  EXPECT_FALSE(sw.points.back().stable);
}

// The Campbell diagram's stability threshold (`rotordem modes --rpm FROM:TO:STEP`: films
// linearised at each speed's static equilibrium by central differences) against the
// reference's balanced-rotor Hopf threshold (analytic Capone derivatives, 6936.9 rpm). The
// difference step of the DEM's film coefficients and the bisection (0.1 rpm) leave ~1e-5;
// 1e-4 relative (0.7 rpm) is the check.
constexpr double kThresholdRelative = 1e-4;

TEST(DemVsReference, CampbellStabilityThresholdIsTheReferenceHopfSpeed) {
  const auto scene = api::load_scene_text(read("api/examples/adiletta_rig.json"));
  ASSERT_TRUE(scene.ok());
  core::CampbellOptions o;
  o.from_rpm = 6000.0;
  o.to_rpm = 7500.0;
  o.step_rpm = 500.0;
  const core::CampbellResult r = core::campbell(*scene.value, *scene.model, o);
  ASSERT_TRUE(r.threshold_found);
  const ref::HopfThreshold h = ref::balanced_hopf_threshold(ref::adiletta_reading_a(), 3000.0, 10000.0);
  ASSERT_TRUE(h.found);
  std::cout << "Campbell threshold " << r.threshold_rpm << " rpm (whirl ratio "
            << r.threshold_whirl_ratio << "), reference Hopf " << h.speed_rpm << " rpm (whirl "
            << h.whirl_ratio << ")\n";
  EXPECT_NEAR(r.threshold_rpm / h.speed_rpm, 1.0, kThresholdRelative);
  EXPECT_NEAR(r.threshold_whirl_ratio, h.whirl_ratio, 1e-3);
  EXPECT_TRUE(r.speeds.front().stable);
  EXPECT_FALSE(r.speeds.back().stable);
}

std::string reference_regime(const ref::RegimeResult& r) {
  switch (r.regime) {
    case ref::Regime::periodic:
      return "period-" + std::to_string(r.period);
    case ref::Regime::quasi_periodic:
      return "quasi-periodic";
    case ref::Regime::chaotic:
      return "chaotic";
    default:
      return "undecided";
  }
}

TEST(DemVsReference, SameRegimeAtTheTestSpeeds) {
  nlohmann::json job = nlohmann::json::parse(read("api/examples/adiletta_sweep.json"));
  const std::vector<double> speeds = {3000, 4600, 5000, 5400, 6000, 6083, 8000};
  job["sweep"] = {{"speeds_rpm", speeds}, {"start", "cold"}, {"direction", "up"}};
  job["numerics"]["integrator"] = "rk4";
  job["numerics"]["steps_per_revolution"] = kStepsPerRevolution;
  job["run"]["transient"] = "fixed";
  job["run"]["discard_revolutions"] = 1500;  // as the reference
  const auto loaded = api::load_job(job);
  ASSERT_TRUE(loaded.ok());
  const core::SweepResult dem = core::run_sweep(*loaded.value, loaded.model, 0);
  ASSERT_EQ(dem.speeds.size(), speeds.size());
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    ref::RegimeOptions ro;
    ro.steps_per_rev = kStepsPerRevolution;
    const ref::RegimeResult r = ref::classify_regime(ref::adiletta_reading_a(), speeds[k], ro);
    const std::string expected = reference_regime(r);
    const std::string& got = dem.speeds[k].classification.regime;
    std::cout << speeds[k] << " rpm: DEM " << got << " (confidence "
              << dem.speeds[k].classification.confidence << "), reference " << expected << "\n";
    if (expected.rfind("period-", 0) == 0) {
      EXPECT_EQ(got, expected) << speeds[k] << " rpm";
    } else {
      // Reference quasi-periodic / chaotic / undecided (6000 rpm sits on the chaos threshold,
      // see REFERENCE.md): the DEM must not find a period.
      EXPECT_TRUE(got == "quasi-periodic" || got == "chaotic") << speeds[k] << " rpm: " << got;
      if (expected == "quasi-periodic") {
        EXPECT_EQ(got, expected) << speeds[k] << " rpm";
      }
    }
  }
}

}  // namespace
