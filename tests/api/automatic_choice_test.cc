// What `integrator: automatic` picks for the bundled scenes (core/run/integrators/select.h), and the
// reachability rules that put a scene with a contact pair into the oil-film regime: a rotor on
// rigid links inside bearings of smaller clearance, and a rotor on stiff bending links whose
// bounded deflection keeps it inside the case gap.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "api/scene_json.h"
#include "core/run/integrators/select.h"
#include "core/run/simulate.h"
#include "tests/api/test_util.h"

namespace rotordem::api {
namespace {

using testing::format_issues;
using testing::read_json;
using testing::source_path;

nlohmann::json example(const std::string& stem) {
  return read_json(source_path("api/examples/" + stem + ".json"));
}

core::IntegratorChoice choice(const nlohmann::json& scene, double rpm) {
  const auto loaded = load_scene(scene);
  EXPECT_TRUE(loaded.ok()) << format_issues(loaded.errors);
  if (!loaded.ok()) return {};
  return core::choose_integrator(*loaded.model, core::RunConfig{}, core::rpm_to_rad_s(rpm));
}

// The case ring of the Adiletta scenes, as a radial gap around the rotor disk [m].
void set_case_gap(nlohmann::json& scene, double gap) {
  double rotor_radius = 0.0;
  for (const auto& e : scene["elements"]) {
    if (e["name"] == "rotor") rotor_radius = e["radius"].get<double>();
  }
  for (auto& e : scene["elements"]) {
    if (e["name"] == "case") e["radius"] = rotor_radius + gap;
  }
}

TEST(AutomaticChoice, RigidRigIsOilFilmAndRk4) {
  for (double rpm : {3000.0, 8000.0}) {
    const core::IntegratorChoice c = choice(example("adiletta_rig"), rpm);
    EXPECT_EQ(c.regime, core::SceneRegime::oil_film) << rpm;
    EXPECT_EQ(c.kind, core::IntegratorKind::rk4) << rpm << ": " << c.reason;
  }
}

// K_E = 2.2e9 N/m: the links' natural frequency (about 16 900 rad/s for the rotor disk) is 6.7
// times 3X at 8000 rpm, the deflection bound a few micrometres against 0.75 mm of margin. The
// method is a fixed-step one (RK4, or the leapfrog where the links make RK4 stiff): an exactly
// periodic Poincare map, not dopri5's step noise.
TEST(AutomaticChoice, RotorOnStiffLinksCannotReachTheCase) {
  for (double rpm : {3000.0, 8000.0}) {
    const core::IntegratorChoice c = choice(example("adiletta_rig_flexible"), rpm);
    EXPECT_EQ(c.regime, core::SceneRegime::oil_film) << rpm << ": " << c.reason;
    EXPECT_NE(c.kind, core::IntegratorKind::dopri5) << rpm << ": " << c.reason;
  }
}

TEST(AutomaticChoice, RotorOnLinksNearTheCaseOrOnSoftLinksMayRub) {
  // The case 2 um outside the journals' reach (C = 0.25 mm): inside ten times the deflection
  // bound (0.8 um at 3000 rpm, dominated by the journals' 3X acceleration carried by the links).
  nlohmann::json close = example("adiletta_rig_flexible");
  set_case_gap(close, 0.252e-3);
  EXPECT_EQ(choice(close, 3000.0).regime, core::SceneRegime::rub);
  // Soft links (natural frequency 80 rad/s, below 3X): no quasi-static bound.
  nlohmann::json soft = example("adiletta_rig_flexible");
  for (auto& l : soft["bending_links"]) l["stiffness"] = 1e5;
  const core::IntegratorChoice c = choice(soft, 3000.0);
  EXPECT_EQ(c.regime, core::SceneRegime::rub);
  EXPECT_EQ(c.kind, core::IntegratorKind::dopri5) << c.reason;
  // The rigid rig with the case inside the bearing clearance's reach rubs too.
  nlohmann::json rigid = example("adiletta_rig");
  set_case_gap(rigid, 0.2e-3);
  EXPECT_EQ(choice(rigid, 3000.0).regime, core::SceneRegime::rub);
}

TEST(AutomaticChoice, RubJeffcottIsDopri5AndTheTrainIsStiffMultiSpan) {
  const core::IntegratorChoice rub = choice(example("jeffcott_rub"), 9549.3);
  EXPECT_EQ(rub.regime, core::SceneRegime::rub);
  EXPECT_EQ(rub.kind, core::IntegratorKind::dopri5);
  const core::IntegratorChoice train = choice(example("turbine_generator"), 3000.0);
  EXPECT_EQ(train.regime, core::SceneRegime::multi_span);
  EXPECT_EQ(train.kind, core::IntegratorKind::leapfrog) << train.reason;
}

}  // namespace
}  // namespace rotordem::api
