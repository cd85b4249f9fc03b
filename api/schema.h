// JSON Schemas (2020-12) of the scene and job documents, generated from the parser's field
// tables (api/detail/scene_fields.h, job_fields.h): same required fields, defaults, ranges,
// enums, and additionalProperties false. The files api/schema/*.schema.json are their output
// (rotordem_schema_gen); a test keeps them identical.
#pragma once

#include <nlohmann/json.hpp>

namespace rotordem::api {

nlohmann::json scene_schema();
nlohmann::json job_schema();         // self-contained: the scene's definitions are in its $defs
nlohmann::json run_config_schema();  // the RunConfig document of parse_run_config()

}  // namespace rotordem::api
