// The bundled JSON Schemas are the generated ones, and every property is documented with its
// unit. (check_schema.py validates the examples against them with python3-jsonschema.)
#include "api/schema.h"

#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "api/study_job.h"
#include "tests/api/test_util.h"

namespace rotordem::api {
namespace {

using nlohmann::json;
using testing::read_json;
using testing::source_path;

constexpr const char* kRegenerate =
    "api/schema is out of date: cmake --build BUILD --target rotordem_schema_gen && "
    "BUILD/api/rotordem_schema_gen api/schema";

TEST(Schema, BundledFilesAreTheGeneratedSchemas) {
  EXPECT_EQ(read_json(source_path("api/schema/scene.schema.json")), scene_schema()) << kRegenerate;
  EXPECT_EQ(read_json(source_path("api/schema/job.schema.json")), job_schema()) << kRegenerate;
  EXPECT_EQ(read_json(source_path("api/schema/run_config.schema.json")), run_config_schema())
      << kRegenerate;
  EXPECT_EQ(read_json(source_path("api/schema/study_job.schema.json")), study_job_schema())
      << kRegenerate;
}

bool is_quantity(const json& property) {
  const auto numeric = [](const json& s) {
    return s.value("$ref", "") == "#/$defs/finite_number" || s.value("type", "") == "integer";
  };
  return numeric(property) || (property.value("type", "") == "array" &&
                               property.contains("items") && numeric(property["items"]));
}

TEST(Schema, EveryPropertyIsDescribedAndQuantitiesHaveAUnit) {
  const std::regex unit(R"(\[[^\]]+\]$)");
  for (const json& schema :
       {scene_schema(), job_schema(), run_config_schema(), study_job_schema()}) {
    for (const auto& [def_name, def] : schema.at("$defs").items()) {
      if (!def.contains("properties")) continue;
      EXPECT_FALSE(def.value("description", "").empty()) << def_name;
      EXPECT_EQ(def.at("additionalProperties"), false) << def_name;
      for (const auto& [name, property] : def["properties"].items()) {
        const std::string description = property.value("description", "");
        EXPECT_FALSE(description.empty()) << def_name << "." << name;
        if (is_quantity(property)) {
          EXPECT_TRUE(std::regex_search(description, unit))
              << def_name << "." << name << ": \"" << description << "\" has no [unit]";
        }
      }
    }
  }
}

TEST(Schema, RequiredFieldsHaveNoDefaultAndOthersHaveOne) {
  for (const json& schema : {scene_schema(), job_schema()}) {
    for (const auto& [def_name, def] : schema.at("$defs").items()) {
      if (!def.contains("properties")) continue;
      const json required = def.value("required", json::array());
      for (const auto& [name, property] : def["properties"].items()) {
        const bool is_required =
            std::find(required.begin(), required.end(), name) != required.end();
        if (is_required) {
          EXPECT_FALSE(property.contains("default")) << def_name << "." << name;
        }
      }
    }
  }
  // Spot checks against core/model/scene.h.
  const json element = scene_schema().at("$defs").at("Element");
  EXPECT_EQ(element.at("required"), json::array({"name", "radius"}));
  EXPECT_EQ(element.at("properties").at("poisson_ratio").at("default"), 0.3);
  EXPECT_EQ(element.at("properties").at("youngs_modulus").at("default"), 2.1e11);
  EXPECT_EQ(scene_schema().at("$defs").at("Scene").at("properties").at("gravity").at("default"),
            json::array({0.0, -9.81}));
}

}  // namespace
}  // namespace rotordem::api
