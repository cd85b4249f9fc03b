// The one call into core::compile() (core/model/compile.h), shared by the scene and job loaders.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "api/load_result.h"
#include "core/model/scene.h"

namespace rotordem::api::detail {

// Compiles `scene` and appends its errors and warnings with `pointer_prefix` ("" for a scene
// document, "/scene" for the scene inside a job) put in front of their pointers.
void compile_scene(const core::Scene& scene, std::string_view pointer_prefix,
                   std::shared_ptr<const core::Model>& model, std::vector<Issue>& errors,
                   std::vector<Issue>& warnings);

// Whether any error is at `pointer` or below it.
bool has_errors_under(const std::vector<Issue>& errors, std::string_view pointer);

}  // namespace rotordem::api::detail
