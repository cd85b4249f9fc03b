#include "api/scene_json.h"

#include "api/detail/compile_scene.h"
#include "api/detail/scene_fields.h"
#include "api/json_text.h"

namespace rotordem::api {

LoadResult<core::Scene> parse_scene(const nlohmann::json& doc) {
  LoadResult<core::Scene> result;
  core::Scene scene;
  if (detail::read_document(doc, "", scene, result.errors)) result.value = std::move(scene);
  return result;
}

LoadResult<core::Scene> load_scene(const nlohmann::json& doc) {
  LoadResult<core::Scene> result = parse_scene(doc);
  if (!result.ok()) return result;
  detail::compile_scene(*result.value, "", result.model, result.errors, result.warnings);
  if (!result.ok()) result.value.reset();
  return result;
}

LoadResult<core::Scene> load_scene_text(std::string_view text) {
  LoadResult<core::Scene> result;
  const auto doc = parse_json_text(text, result.errors);
  return doc ? load_scene(*doc) : result;
}

nlohmann::json scene_to_json(const core::Scene& scene) { return detail::to_json_value(scene); }

}  // namespace rotordem::api
