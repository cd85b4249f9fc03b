// The bundled examples (api/examples/): every valid one loads and is physically what it claims;
// every invalid one is rejected with the errors its NAME.expect.json lists.
//
// NAME.expect.json is an object or a list of objects
//   {"pointer": "/elements/0/mass", "message_contains": "must be >= 0", "layer": L,
//    "in_schema": B}
// with L "syntax" (the JSON text loader), "parser" (api/) or "compile" (core::compile()), and B
// whether the JSON Schema expresses the rule too (checked by check_schema.py). Messages match
// case-insensitively. Examples whose errors come from compile() form the separate suite
// CompileLevelInvalidExamples: they need core/model/compile.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "api/job_json.h"
#include "api/json_text.h"
#include "api/scene_json.h"
#include "tests/api/test_util.h"

namespace rotordem::api {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::format_issues;
using testing::has_issue;
using testing::read_json;
using testing::read_text;
using testing::source_path;

const std::vector<std::string> kSceneExamples = {"adiletta_rig", "adiletta_rig_flexible",
                                                 "jeffcott_rub", "long_shaft", "torsion_two_disk",
                                                 "turbine_generator"};
const std::vector<std::string> kJobExamples = {"adiletta_sweep", "jeffcott_rub_sweep"};
const std::set<std::string> kLayers = {"syntax", "parser", "compile"};

// Physical checks of the examples.
constexpr double kExactTolerance = 1e-12;     // sums and differences of the given decimals
constexpr double kFourDigitTolerance = 1e-3;  // relative: values the brief rounds to 4 digits
constexpr double kSixDigitTolerance = 1e-6;   // relative: 9549.3 rpm, 4487.99 N m/rad

fs::path example_path(const std::string& stem) {
  return source_path("api/examples/" + stem + ".json");
}
fs::path invalid_path(const std::string& stem, const std::string& suffix = ".json") {
  return source_path("api/examples/invalid/" + stem + suffix);
}

struct Expected {
  std::string pointer;
  std::string message_contains;
  std::string layer;
  bool in_schema = false;
};

std::vector<Expected> read_expected(const std::string& stem) {
  json doc = read_json(invalid_path(stem, ".expect.json"));
  if (doc.is_object()) doc = json::array({doc});
  std::vector<Expected> out;
  for (const json& e : doc) {
    out.push_back({e.at("pointer").get<std::string>(), e.at("message_contains").get<std::string>(),
                   e.at("layer").get<std::string>(), e.at("in_schema").get<bool>()});
  }
  return out;
}

bool is_compile_level(const std::vector<Expected>& expected) {
  for (const Expected& e : expected) {
    if (e.layer == "compile") return true;
  }
  return false;
}

std::vector<std::string> invalid_stems() {
  std::vector<std::string> stems;
  for (const auto& entry : fs::directory_iterator(source_path("api/examples/invalid"))) {
    const std::string name = entry.path().filename().string();
    if (name.ends_with(".json") && !name.ends_with(".expect.json")) {
      stems.push_back(name.substr(0, name.size() - std::string(".json").size()));
    }
  }
  std::sort(stems.begin(), stems.end());
  return stems;
}

std::vector<std::string> invalid_stems(bool compile_level) {
  std::vector<std::string> out;
  for (const std::string& stem : invalid_stems()) {
    if (is_compile_level(read_expected(stem)) == compile_level) out.push_back(stem);
  }
  return out;
}

// A job document has a "scene"; anything else (including text that is not JSON) is a scene.
bool is_job_document(const std::string& text) {
  std::vector<Issue> ignored;
  const auto doc = parse_json_text(text, ignored);
  return doc && doc->is_object() && doc->contains("scene");
}

std::vector<Issue> load_errors(const std::string& text) {
  return is_job_document(text) ? load_job_text(text).errors : load_scene_text(text).errors;
}

std::string describe(const Expected& e) { return e.pointer + ": ..." + e.message_contains; }

std::string test_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

// ---- invalid examples ----

TEST(InvalidExampleFiles, EachHasAConsistentExpectation) {
  ASSERT_FALSE(invalid_stems().empty());
  for (const std::string& stem : invalid_stems()) {
    SCOPED_TRACE(stem);
    ASSERT_TRUE(fs::exists(invalid_path(stem, ".expect.json")));
    const auto expected = read_expected(stem);
    ASSERT_FALSE(expected.empty());
    for (const Expected& e : expected) {
      EXPECT_TRUE(kLayers.contains(e.layer)) << e.layer;
      // compile() only runs on a document that parsed, so layers cannot be mixed.
      EXPECT_EQ(e.layer == "compile", is_compile_level(expected));
    }
  }
  for (const auto& entry : fs::directory_iterator(source_path("api/examples/invalid"))) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with(".expect.json")) continue;
    EXPECT_TRUE(fs::exists(invalid_path(name.substr(0, name.size() - 12)))) << name;
  }
}

class InvalidExamples : public ::testing::TestWithParam<std::string> {};

TEST_P(InvalidExamples, ReportsExactlyTheExpectedErrors) {
  const auto expected = read_expected(GetParam());
  const auto errors = load_errors(read_text(invalid_path(GetParam())));
  EXPECT_EQ(errors.size(), expected.size()) << format_issues(errors);
  for (const Expected& e : expected) {
    EXPECT_TRUE(has_issue(errors, e.pointer, e.message_contains))
        << "expected " << describe(e) << "\ngot:\n"
        << format_issues(errors);
  }
}

INSTANTIATE_TEST_SUITE_P(Api, InvalidExamples, ::testing::ValuesIn(invalid_stems(false)),
                         test_name);

class CompileLevelInvalidExamples : public ::testing::TestWithParam<std::string> {};

TEST_P(CompileLevelInvalidExamples, PassesTheParserAndFailsCompile) {
  const std::string text = read_text(invalid_path(GetParam()));
  ASSERT_FALSE(is_job_document(text)) << "compile-level examples are scene documents";
  const auto parsed = parse_scene(json::parse(text));
  EXPECT_TRUE(parsed.ok()) << "the parser must accept it (the error is compile()'s):\n"
                           << format_issues(parsed.errors);
  const auto loaded = load_scene_text(text);
  EXPECT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.model, nullptr);
  for (const Expected& e : read_expected(GetParam())) {
    EXPECT_TRUE(has_issue(loaded.errors, e.pointer, e.message_contains))
        << "expected " << describe(e) << "\ngot:\n"
        << format_issues(loaded.errors);
  }
}

INSTANTIATE_TEST_SUITE_P(Api, CompileLevelInvalidExamples, ::testing::ValuesIn(invalid_stems(true)),
                         test_name);

// ---- valid examples ----

TEST(ValidExamples, EveryBundledExampleIsListed) {
  std::set<std::string> listed(kSceneExamples.begin(), kSceneExamples.end());
  listed.insert(kJobExamples.begin(), kJobExamples.end());
  std::set<std::string> found;
  for (const auto& entry : fs::directory_iterator(source_path("api/examples"))) {
    if (entry.path().extension() == ".json") found.insert(entry.path().stem().string());
  }
  EXPECT_EQ(found, listed);
}

TEST(ValidExamples, ScenesParse) {
  for (const std::string& stem : kSceneExamples) {
    const auto result = parse_scene(read_json(example_path(stem)));
    EXPECT_TRUE(result.ok()) << stem << ":\n" << format_issues(result.errors);
  }
  for (const std::string& stem : kJobExamples) {
    const auto result = parse_scene(read_json(example_path(stem)).at("scene"));
    EXPECT_TRUE(result.ok()) << stem << "/scene:\n" << format_issues(result.errors);
  }
}

TEST(ValidExamples, SweepEmbedsTheRigUnchanged) {
  EXPECT_EQ(read_json(example_path("adiletta_sweep")).at("scene"),
            read_json(example_path("adiletta_rig")));
  EXPECT_EQ(read_json(example_path("jeffcott_rub_sweep")).at("scene"),
            read_json(example_path("jeffcott_rub")));
}

TEST(CompileLevelValidExamples, ScenesLoad) {
  for (const std::string& stem : kSceneExamples) {
    const auto result = load_scene(read_json(example_path(stem)));
    EXPECT_TRUE(result.ok()) << stem << ":\n" << format_issues(result.errors);
    EXPECT_NE(result.model, nullptr) << stem;
    EXPECT_TRUE(result.warnings.empty()) << stem << ":\n" << format_issues(result.warnings);
  }
}

TEST(CompileLevelValidExamples, SweepLoads) {
  const auto result = load_job(read_json(example_path("adiletta_sweep")));
  ASSERT_TRUE(result.ok()) << format_issues(result.errors);
  EXPECT_NE(result.model, nullptr);
  EXPECT_EQ(result.value->sweep.speeds_rpm.size(), 501u);
}

// ---- what the examples claim ----

core::Scene scene_of(const std::string& stem) {
  auto result = parse_scene(read_json(example_path(stem)));
  if (!result.ok()) throw std::runtime_error(stem + ":\n" + format_issues(result.errors));
  return *result.value;
}

const core::ElementDesc& element(const core::Scene& s, const std::string& name) {
  for (const core::ElementDesc& e : s.elements) {
    if (e.name == name) return e;
  }
  throw std::runtime_error("no element " + name);
}

void expect_reading_a(const std::string& stem) {
  SCOPED_TRACE(stem);
  const core::Scene s = scene_of(stem);
  const auto& rotor = element(s, "rotor");
  const auto& journal = element(s, "journal_left");
  // M = 16.69 kg of the paper, split into the rotor and two journal necks.
  EXPECT_NEAR(rotor.mass + journal.mass + element(s, "journal_right").mass, 16.69, kExactTolerance);
  // Steel necks D = 80 mm, L = 16 mm: J = m r^2 / 2.
  EXPECT_NEAR(journal.polar_inertia, 0.5 * journal.mass * journal.radius * journal.radius,
              kExactTolerance);
  EXPECT_NEAR(rotor.polar_inertia / (0.5 * rotor.mass * rotor.radius * rotor.radius), 1.0,
              kFourDigitTolerance);
  ASSERT_EQ(s.bearings.size(), 2u);
  for (const core::BearingDesc& b : s.bearings) {
    const auto& j = element(s, b.journal);
    const auto& h = element(s, b.housing);
    EXPECT_EQ(j.shape, core::ElementShape::disk);
    EXPECT_EQ(h.shape, core::ElementShape::ring);
    EXPECT_NEAR(b.diameter, 2.0 * j.radius, kExactTolerance);  // reading A: D is the journal
    EXPECT_NEAR(h.radius - j.radius, b.clearance, kExactTolerance);
    EXPECT_NEAR(b.length / b.diameter, 0.2, kExactTolerance);
  }
  // 1 mm radial clearance between rotor and case: no rub in the validation runs.
  EXPECT_NEAR(element(s, "case").radius - rotor.radius, 1.0e-3, kExactTolerance);
  // Dimensionless unbalance rho = m_u r_u / (M C) = 0.1701 (docs/physics.md 1.6).
  const auto& u = s.unbalances.at(0);
  EXPECT_NEAR(u.mass * u.eccentricity / 16.69 / s.bearings[0].clearance / 0.1701, 1.0,
              kFourDigitTolerance);
}

TEST(ExamplePhysics, AdilettaRigIsReadingA) { expect_reading_a("adiletta_rig"); }
TEST(ExamplePhysics, AdilettaRigFlexibleIsReadingA) { expect_reading_a("adiletta_rig_flexible"); }

TEST(ExamplePhysics, AdilettaRigsDifferOnlyInTheirBendingLinks) {
  json rigid = read_json(example_path("adiletta_rig"));
  json flexible = read_json(example_path("adiletta_rig_flexible"));
  for (const json& link : rigid.at("bending_links")) EXPECT_EQ(link.at("rigid"), true);
  for (const json& link : flexible.at("bending_links")) {
    EXPECT_EQ(link.at("stiffness"), 2.2e9);  // rigid-rotor reading: mode ~20x the top speed
    EXPECT_EQ(link.at("damping"), 3700.0);
    EXPECT_EQ(link.value("rigid", false), false);
  }
  for (json* doc : {&rigid, &flexible}) {
    for (const char* key : {"name", "description", "bending_links"}) doc->erase(key);
  }
  EXPECT_EQ(rigid, flexible);
}

TEST(ExamplePhysics, JeffcottRubIsAtResonanceWithZetaPointOne) {
  const core::Scene s = scene_of("jeffcott_rub");
  const auto& rotor = element(s, "rotor");
  double k = 0.0, c = 0.0;
  for (const core::BendingLinkDesc& l : s.bending_links) {
    k += l.stiffness;
    c += l.damping;
  }
  const double omega_n = std::sqrt(k / rotor.mass);
  EXPECT_NEAR(omega_n, 1000.0, kExactTolerance);
  EXPECT_NEAR(c / (2.0 * std::sqrt(k * rotor.mass)), 0.1, kExactTolerance);
  const double delta = element(s, "case").radius - rotor.radius;
  EXPECT_NEAR(delta, 1.0e-4, kExactTolerance);
  const auto& u = s.unbalances.at(0);
  EXPECT_NEAR(u.mass * u.eccentricity / rotor.mass / delta, 0.4, kExactTolerance);
  const double omega = s.drive.speed_rpm * 2.0 * std::numbers::pi / 60.0;
  EXPECT_NEAR(omega / omega_n, 1.0, kSixDigitTolerance);
}

TEST(ExamplePhysics, TorsionTwoDiskIsASteelShaft) {
  const core::Scene s = scene_of("torsion_two_disk");
  constexpr double kShear = 80e9, kDiameter = 0.020, kLength = 0.28;  // [Pa], [m], [m]
  const double k_g = kShear * std::numbers::pi * std::pow(kDiameter, 4) / 32.0 / kLength;
  ASSERT_EQ(s.torsion_links.size(), 1u);
  EXPECT_NEAR(s.torsion_links[0].stiffness / k_g, 1.0, kSixDigitTolerance);
  EXPECT_EQ(element(s, "motor").spin, core::SpinMode::driven);
  EXPECT_EQ(element(s, "load").spin, core::SpinMode::free);
  for (const core::ElementDesc& e : s.elements) {
    EXPECT_EQ(e.support.kind, core::SupportKind::fixed) << e.name;
    EXPECT_NEAR(e.polar_inertia, 0.5 * e.mass * e.radius * e.radius, kExactTolerance) << e.name;
  }
}

}  // namespace
}  // namespace rotordem::api
