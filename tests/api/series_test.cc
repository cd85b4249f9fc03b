// The registry of result series (core/run/series.h) is what the writers, the OpenAPI document
// and the cost estimate read: these tests fail when one of them lists another set of series or
// columns than the registry.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "api/result_json.h"
#include "core/run/series.h"
#include "synthetic_result.h"
#include "test_util.h"

namespace rotordem::api {
namespace {

using nlohmann::json;

std::set<std::string> segments() {
  std::set<std::string> out;
  for (const core::SeriesInfo& info : core::kSeries) out.emplace(info.path_segment);
  return out;
}

std::set<std::string> as_set(const json& array) {
  std::set<std::string> out;
  for (const json& v : array) out.insert(v.get<std::string>());
  return out;
}

TEST(SeriesRegistry, NamesAreUnique) {
  std::set<std::string> groups, keys, paths, links;
  for (const core::SeriesInfo& info : core::kSeries) {
    EXPECT_TRUE(groups.emplace(info.hdf5_group).second) << info.hdf5_group;
    EXPECT_TRUE(keys.emplace(info.json_key).second) << info.json_key;
    EXPECT_TRUE(paths.emplace(info.path_segment).second) << info.path_segment;
    EXPECT_TRUE(links.emplace(info.link).second) << info.link;
    ASSERT_GT(info.num_columns, 0u);
    EXPECT_EQ(info.columns[0].name, "t") << info.hdf5_group << ": the first column is the time";
    std::set<std::string> columns;
    for (std::size_t c = 0; c < info.num_columns; ++c) {
      EXPECT_TRUE(columns.emplace(info.columns[c].name).second) << info.columns[c].name;
      EXPECT_FALSE(info.columns[c].unit.empty()) << info.columns[c].name;
    }
  }
}

// api/openapi.json is written by hand: its series enums and result links must be the
// registry's (add a series there when it is added to core/run/series.h).
TEST(SeriesRegistry, OpenApiDocumentListsEverySeries) {
  const json doc = testing::read_json(testing::source_path("api/openapi.json"));
  const json& item = doc.at("paths").at("/v1/jobs/{id}/speeds/{k}/{series}");
  bool found = false;
  for (const json& p : item.at("parameters")) {
    if (p.value("name", "") != "series") continue;
    found = true;
    EXPECT_EQ(as_set(p.at("schema").at("enum")), segments());
  }
  EXPECT_TRUE(found) << "no {series} path parameter";
  const json& schemas = doc.at("components").at("schemas");
  EXPECT_EQ(as_set(schemas.at("SeriesSlice").at("properties").at("kind").at("enum")), segments());
  const json& links = schemas.at("SpeedResult").at("properties").at("links").at("properties");
  for (const core::SeriesInfo& info : core::kSeries) {
    EXPECT_TRUE(links.contains(std::string(info.link))) << info.link;
  }
  // Every other schema of per-speed series links (the speeds page has its own copy).
  std::vector<const json*> stack = {&doc};
  while (!stack.empty()) {
    const json* node = stack.back();
    stack.pop_back();
    if (node->is_object()) {
      const auto props = node->find("properties");
      if (props != node->end() && props->is_object() && props->contains("orbit") &&
          props->contains("poincare")) {
        for (const core::SeriesInfo& info : core::kSeries) {
          EXPECT_TRUE(props->contains(std::string(info.link))) << info.link;
        }
      }
    }
    if (node->is_structured()) {
      for (const json& child : *node) stack.push_back(&child);
    }
  }
}

// The JSON writer emits every kind under its key, every column with the registry's unit.
TEST(SeriesRegistry, JsonWriterFollowsTheRegistry) {
  const core::RunResult result = testing::synthetic_result();
  const json out = run_series_to_json(result);
  ASSERT_EQ(out.size(), core::kSeries.size());
  core::for_each_series(result, [&](const core::SeriesInfo& info, const auto& all) {
    const json& kind = out.at(std::string(info.json_key));
    ASSERT_EQ(kind.size(), all.size()) << info.json_key;
    for (const auto& series : all) {
      const json& columns = kind.at(core::series_name(series));
      ASSERT_EQ(columns.size(), info.num_columns);
      for (std::size_t c = 0; c < info.num_columns; ++c) {
        const json& column = columns.at(std::string(info.columns[c].name));
        EXPECT_EQ(column.at("unit"), info.columns[c].unit);
        EXPECT_EQ(column.at("values").size(), series.t.size()) << info.columns[c].name;
        EXPECT_EQ(column.contains("codes"), info.columns[c].codes != core::ColumnCodes::none);
      }
    }
  });
}

// Every column of the registry is a member of its series type, in the same order: a column
// written from the wrong member would show as a wrong length (t vs the rest) or a wrong value.
TEST(SeriesRegistry, BindingsReadTheirOwnMembers) {
  core::BearingSeries b;
  b.t = {1.0};
  b.force_x = {2.0};
  b.force_y = {3.0};
  b.eccentricity = {0.5};
  std::vector<std::string> names;
  std::vector<double> values;
  core::for_each_column(b, [&](const core::ColumnInfo& c, const auto& v) {
    names.emplace_back(c.name);
    values.push_back(static_cast<double>(v.at(0)));
  });
  EXPECT_EQ(names, (std::vector<std::string>{"t", "force_x", "force_y", "eccentricity"}));
  EXPECT_EQ(values, (std::vector<double>{1.0, 2.0, 3.0, 0.5}));
}

}  // namespace
}  // namespace rotordem::api
