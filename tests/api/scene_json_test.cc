// Scene JSON: round trip, defaults, and the parser's error reporting (types, ranges, pointers).
#include "api/scene_json.h"

#include <gtest/gtest.h>

#include <string>

#include "api/detail/scene_fields.h"
#include "api/json_text.h"
#include "tests/api/test_util.h"

namespace rotordem::api {
namespace {

using nlohmann::json;
using testing::format_issues;
using testing::has_issue;
using testing::read_json;
using testing::source_path;

// A scene in which every field differs from its default.
core::Scene full_scene() {
  core::Scene s;
  s.name = "full";
  s.description = "every field set";
  core::ElementDesc rotor;
  rotor.name = "rotor";
  rotor.shape = core::ElementShape::ring;
  rotor.mass = 2.0;
  rotor.polar_inertia = 0.01;
  rotor.radius = 0.05;
  rotor.youngs_modulus = 2.0e11;
  rotor.poisson_ratio = 0.29;
  rotor.friction = 0.15;
  rotor.spin = core::SpinMode::free;
  rotor.support = {core::SupportKind::spring, 1.0e6, 2.0e6, 10.0, 20.0};
  rotor.initial_position = {1.0e-5, -2.0e-5};
  rotor.initial_velocity = {0.1, -0.2};
  rotor.initial_spin_rate = 314.0;
  s.elements = {rotor};
  s.bending_links = {{"a", "b", 1.0e7, 50.0, true}};
  s.torsion_links = {{"c", "d", 4000.0, 0.1}};
  core::ContactLawDesc law;
  law.law = core::NormalLaw::linear;
  law.linear_stiffness = 2.0e7;
  law.restitution = 0.7;
  law.damping = core::ContactDamping::paper;
  law.friction = 0.3;
  law.effective_radius = 0.02;
  law.tangential_spring = false;
  s.contacts = {{"rotor", "case", law}};
  core::BearingDesc bearing;
  bearing.journal = "j";
  bearing.housing = "h";
  bearing.model = core::BearingModel::ocvirk_pi;
  bearing.length = 0.016;
  bearing.diameter = 0.08;
  bearing.clearance = 2.5e-4;
  bearing.viscosity = 0.0176;
  bearing.supply_pressure = 1.0e5;
  bearing.max_film_eccentricity = 0.95;
  bearing.contact = law;
  s.bearings = {bearing};
  s.unbalances = {{"rotor", 0.01, 0.06, 0.5}};
  core::ShaftDesc shaft;
  shaft.name = "shaft";
  shaft.segments = {{0.28, 0.02, 0.005, 2.0e11, 7.9e10, 7800.0, 4}};
  shaft.stations = {{"j", 0.1}};
  shaft.torsion = true;
  shaft.stiffness_proportional_damping = 1.0e-4;
  shaft.torsion_damping = 2.0e-4;
  s.shafts = {shaft};
  s.gravity = {0.0, -9.80665};
  s.drive = {3000.0, 100.0, 0.5};
  return s;
}

// Expects every leaf of `value` to differ from the same leaf of `defaults` (a default object
// of the same type); `items` gives the default item of each array of objects by its key.
void expect_all_differ(const json& value, const json& defaults, const std::string& pointer,
                       const json& items) {
  for (const auto& [key, v] : value.items()) {
    const std::string p = pointer + "/" + key;
    if (v.is_array() && !v.empty() && v[0].is_object()) {
      ASSERT_TRUE(items.contains(key)) << p;
      for (const json& item : v) expect_all_differ(item, items[key], p, items);
    } else if (v.is_object()) {
      expect_all_differ(v, defaults.at(key), p, items);
    } else if (defaults.contains(key)) {  // absent from the defaults: an optional, set
      EXPECT_NE(v, defaults[key]) << p << " has its default value: the round trip proves nothing";
    }
  }
}

TEST(SceneJson, FullSceneRoundTrips) {
  const json written = scene_to_json(full_scene());
  const json items = {{"elements", detail::to_json_value(core::ElementDesc{})},
                      {"bending_links", detail::to_json_value(core::BendingLinkDesc{})},
                      {"torsion_links", detail::to_json_value(core::TorsionLinkDesc{})},
                      {"contacts", detail::to_json_value(core::ContactDesc{})},
                      {"bearings", detail::to_json_value(core::BearingDesc{})},
                      {"unbalances", detail::to_json_value(core::UnbalanceDesc{})},
                      {"shafts", detail::to_json_value(core::ShaftDesc{})},
                      {"segments", detail::to_json_value(core::ShaftSegmentDesc{})},
                      {"stations", detail::to_json_value(core::ShaftStationDesc{})}};
  expect_all_differ(written, scene_to_json(core::Scene{}), "", items);

  const auto parsed = parse_scene(written);
  ASSERT_TRUE(parsed.ok()) << format_issues(parsed.errors);
  EXPECT_EQ(scene_to_json(*parsed.value), written);
  EXPECT_EQ(parsed.value->elements[0].initial_spin_rate, 314.0);
  EXPECT_EQ(parsed.value->shafts[0].segments[0].divisions, 4);
}

TEST(SceneJson, ExamplesKeepEveryGivenValue) {
  for (const char* stem : {"adiletta_rig", "jeffcott_rub", "torsion_two_disk"}) {
    json doc = read_json(source_path(std::string("api/examples/") + stem + ".json"));
    doc.erase("description");  // free text, not part of core::Scene
    const auto parsed = parse_scene(doc);
    ASSERT_TRUE(parsed.ok()) << format_issues(parsed.errors);
    const json written = scene_to_json(*parsed.value);
    const json leaves = doc.flatten();
    for (const auto& [pointer, value] : leaves.items()) {
      EXPECT_EQ(written.at(json::json_pointer(pointer)), value) << stem << pointer;
    }
    EXPECT_EQ(scene_to_json(*parse_scene(written).value), written) << stem;
  }
}

TEST(SceneJson, AbsentFieldsTakeTheStructDefaults) {
  const auto parsed =
      parse_scene(json::parse(R"({"name": "s", "elements": [{"name": "a", "radius": 0.1}]})"));
  ASSERT_TRUE(parsed.ok()) << format_issues(parsed.errors);
  const core::ElementDesc defaults;
  const core::ElementDesc& e = parsed.value->elements[0];
  EXPECT_EQ(e.shape, defaults.shape);
  EXPECT_EQ(e.mass, defaults.mass);
  EXPECT_EQ(e.youngs_modulus, defaults.youngs_modulus);
  EXPECT_EQ(e.poisson_ratio, defaults.poisson_ratio);
  EXPECT_EQ(e.spin, defaults.spin);
  EXPECT_EQ(e.support.kind, defaults.support.kind);
  EXPECT_FALSE(e.initial_spin_rate.has_value());
  EXPECT_EQ(parsed.value->gravity, core::Scene{}.gravity);
  EXPECT_EQ(parsed.value->drive.speed_rpm, core::DriveDesc{}.speed_rpm);
}

// The errors of parse_scene() on a scene whose only element is `element`.
std::vector<Issue> element_errors(const std::string& element) {
  return parse_scene(json::parse(R"({"name": "s", "elements": [)" + element + "]}")).errors;
}

TEST(SceneJson, IntegersAcceptIntegralNumbersOnly) {
  const auto errors_for = [](const std::string& divisions) {
    return parse_scene(json::parse(
                           R"({"name": "s", "elements": [{"name": "a", "radius": 1}],
                               "shafts": [{"name": "sh", "segments": [{"length": 1,
                               "outer_diameter": 0.02, "divisions": )" +
                           divisions + R"(}], "stations": [{"element": "a", "position": 0}]}]})"))
        .errors;
  };
  EXPECT_TRUE(errors_for("2.0").empty()) << format_issues(errors_for("2.0"));
  const std::string p = "/shafts/0/segments/0/divisions";
  EXPECT_TRUE(has_issue(errors_for("2.5"), p, "must be an integer (>= 1), got number 2.5"));
  EXPECT_TRUE(has_issue(errors_for("0"), p, "must be >= 1, got 0"));
  EXPECT_TRUE(has_issue(errors_for("3e9"), p, "must be in [1, 2147483647], got 3e+09"));
}

TEST(SceneJson, NumbersNameTheirRange) {
  EXPECT_TRUE(has_issue(element_errors(R"({"name": "a", "radius": 0})"), "/elements/0/radius",
                        "must be > 0, got 0"));
  EXPECT_TRUE(has_issue(element_errors(R"({"name": "a", "radius": null})"), "/elements/0/radius",
                        "must be a number (> 0), got null"));
  EXPECT_TRUE(has_issue(element_errors(R"({"name": "a", "radius": true})"), "/elements/0/radius",
                        "must be a number (> 0), got true"));
}

TEST(SceneJson, ContactFrictionTakesMinusOneAsInherit) {
  const auto errors_for = [](const std::string& friction) {
    return parse_scene(json::parse(R"({"name": "s", "elements": [{"name": "a", "radius": 1}],
                                       "contacts": [{"inner": "a", "outer": "b",
                                       "law": {"friction": )" +
                                   friction + "}}]}"))
        .errors;
  };
  EXPECT_TRUE(errors_for("-1").empty());
  EXPECT_TRUE(errors_for("0.3").empty());
  EXPECT_TRUE(
      has_issue(errors_for("-0.5"), "/contacts/0/law/friction", "must be >= 0 or -1, got -0.5"));
}

TEST(SceneJson, Vec2IsATwoArrayOfFiniteNumbers) {
  const auto errors_for = [](const std::string& gravity) {
    return parse_scene(json::parse(R"({"name": "s", "elements": [{"name": "a", "radius": 1}],
                                       "gravity": )" +
                                   gravity + "}"))
        .errors;
  };
  EXPECT_TRUE(
      has_issue(errors_for("[0]"), "/gravity", "array [x, y] of 2 numbers, got an array of 1"));
  EXPECT_TRUE(has_issue(errors_for(R"([0, "a"])"), "/gravity/1", "must be a number"));
  EXPECT_TRUE(has_issue(errors_for("{}"), "/gravity", "got object"));
}

TEST(SceneJson, UnknownFieldsAreRejectedWithAHint) {
  const auto near = element_errors(R"({"name": "a", "radius": 1, "radious": 2})");
  EXPECT_TRUE(has_issue(near, "/elements/0/radious", "did you mean \"radius\"?"));
  const auto far = element_errors(R"({"name": "a", "radius": 1, "colour": "red"})");
  EXPECT_TRUE(has_issue(far, "/elements/0/colour", "allowed fields: name, shape, mass"));
}

TEST(SceneJson, PointersEscapeKeys) {
  const auto errors =
      parse_scene(json::parse(R"({"name": "s", "elements": [{"name": "a", "radius": 1}],
                                  "a/b~c": 1})"))
          .errors;
  EXPECT_TRUE(has_issue(errors, "/a~1b~0c", "unknown field")) << format_issues(errors);
}

TEST(SceneJson, DocumentMustBeAnObject) {
  EXPECT_TRUE(has_issue(parse_scene(json::array()).errors, "", "must be an object, got array"));
}

TEST(SceneJson, ReportsEveryErrorNotTheFirst) {
  const auto errors = parse_scene(json::parse(R"({
    "elements": [{"name": "", "radius": -1, "spin": "fast"}, {"radius": 1, "mass": "heavy"}],
    "gravity": [0], "drive": {"speed_rpm": -5}, "extra": 1})"))
                          .errors;
  EXPECT_EQ(errors.size(), 9u) << format_issues(errors);
  EXPECT_TRUE(has_issue(errors, "/name", "is required"));
  EXPECT_TRUE(has_issue(errors, "/elements/0/name", "non-empty"));
  EXPECT_TRUE(has_issue(errors, "/elements/0/radius", "must be > 0, got -1"));
  EXPECT_TRUE(has_issue(errors, "/elements/0/spin", "must be one of"));
  EXPECT_TRUE(has_issue(errors, "/elements/1/name", "is required"));
  EXPECT_TRUE(has_issue(errors, "/elements/1/mass", "must be a number (>= 0), got string"));
  EXPECT_TRUE(has_issue(errors, "/gravity", "2 numbers"));
  EXPECT_TRUE(has_issue(errors, "/drive/speed_rpm", "must be >= 0, got -5"));
  EXPECT_TRUE(has_issue(errors, "/extra", "unknown field \"extra\""));
}

TEST(JsonText, SyntaxErrorsCarryAPointerAndALine) {
  std::vector<Issue> errors;
  EXPECT_FALSE(parse_json_text("{\"a\": [1,\n 2,, 3]}", errors).has_value());
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/a/2");
  EXPECT_TRUE(
      testing::contains_ignoring_case(errors[0].message, "invalid JSON: parse error at line 2"))
      << errors[0].message;
}

TEST(JsonText, OverflowingNumbersAreNotFinite) {
  std::vector<Issue> errors;
  EXPECT_FALSE(parse_json_text(R"({"g": [0, -1e400]})", errors).has_value());
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/g/1");
  EXPECT_EQ(errors[0].message, "must be a finite number, got -1e400 (overflows a double)");
}

TEST(JsonText, NanAndCommentsAreNotJson) {
  for (const char* text : {R"({"a": NaN})", R"({"a": Infinity})", "{\"a\": 1 // c\n}"}) {
    std::vector<Issue> errors;
    EXPECT_FALSE(parse_json_text(text, errors).has_value()) << text;
    EXPECT_EQ(errors.size(), 1u) << text;
  }
}

TEST(JsonText, ValidTextParses) {
  std::vector<Issue> errors;
  const auto doc = parse_json_text(R"({"a": [1, 2.5, "x"]})", errors);
  ASSERT_TRUE(doc.has_value());
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(doc->at("a").size(), 3u);
}

}  // namespace
}  // namespace rotordem::api
