// Scene JSON <-> core::Scene.
//
// The document's field names are the struct field names of core/model/scene.h, enums are their
// enumerator names, a Vec2 is a 2-array, absent optional fields take the struct defaults; the
// schema is api/schema/scene.schema.json (generated from the same field tables, see
// api/detail/scene_fields.h). Unknown fields are errors.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "api/load_result.h"
#include "core/model/scene.h"

namespace rotordem::api {

// Types, required fields, ranges, enums, unknown fields: every error, each with a JSON Pointer.
// No cross-references and no physics (that is compile()); `model` stays null.
LoadResult<core::Scene> parse_scene(const nlohmann::json& doc);

// parse_scene(), then, if it found no error, core::compile(); compile()'s errors and warnings
// are merged (their pointers point into the same document). On success `model` is set.
LoadResult<core::Scene> load_scene(const nlohmann::json& doc);

// load_scene() of JSON text; a syntax error is reported as an Issue (see parse_json_text).
LoadResult<core::Scene> load_scene_text(std::string_view text);

// Every field, defaults included; parse_scene(scene_to_json(s)) gives s back. The document's
// free-text "description" is not part of core::Scene and is not written.
nlohmann::json scene_to_json(const core::Scene& scene);

}  // namespace rotordem::api
