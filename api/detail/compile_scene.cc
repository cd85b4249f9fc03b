#include "api/detail/compile_scene.h"

#include <string>

#include "core/model/compile.h"

namespace rotordem::api::detail {

namespace {

void append_prefixed(const std::vector<core::CompileIssue>& from, std::string_view prefix,
                     std::vector<Issue>& to) {
  for (const core::CompileIssue& issue : from) {
    to.push_back({std::string(prefix) + issue.pointer, issue.message});
  }
}

}  // namespace

void compile_scene(const core::Scene& scene, std::string_view pointer_prefix,
                   std::shared_ptr<const core::Model>& model, std::vector<Issue>& errors,
                   std::vector<Issue>& warnings) {
  core::CompileResult compiled = core::compile(scene);
  append_prefixed(compiled.errors, pointer_prefix, errors);
  append_prefixed(compiled.warnings, pointer_prefix, warnings);
  if (compiled.ok()) model = std::move(compiled.model);
}

bool has_errors_under(const std::vector<Issue>& errors, std::string_view pointer) {
  for (const Issue& issue : errors) {
    const std::string_view p = issue.pointer;
    if (p.starts_with(pointer) && (p.size() == pointer.size() || p[pointer.size()] == '/')) {
      return true;
    }
  }
  return false;
}

}  // namespace rotordem::api::detail
