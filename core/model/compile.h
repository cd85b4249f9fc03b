// compile(): the only way to make a Model from a Scene (MuJoCo's compiler).
//
// Validation at the edges: the JSON layer (api/) checks shapes and ranges; compile() checks
// the physics and the cross-references (unknown or duplicate names, a contact whose inner
// element is not a disk, an unbalance on an element that does not spin, initial interference,
// ...). Every problem is reported, not just the first, each with a JSON Pointer into the scene
// document (the Scene mirrors the JSON field names) and a reason.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/model/scene.h"

namespace rotordem::core {

struct CompileIssue {
  std::string pointer;  // JSON Pointer into the scene document, e.g. "/contacts/0/outer"
  std::string message;  // the reason, for a human
};

struct CompileResult {
  std::shared_ptr<const Model> model;  // null when errors is not empty
  std::vector<CompileIssue> errors;
  std::vector<CompileIssue> warnings;
  bool ok() const { return errors.empty(); }
};

CompileResult compile(const Scene& scene);

}  // namespace rotordem::core
