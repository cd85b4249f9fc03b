// LoadResult: what the JSON loaders of api/ return (a validated value or every error found).
//
// Errors and warnings are core::CompileIssue, so the parser's issues and compile()'s issues are
// one type: {pointer, message}, the pointer an RFC 6901 JSON Pointer into the document that was
// loaded ("" = the whole document). A loader reports every problem it finds, never only the
// first; `value` is set exactly when `errors` is empty.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "core/model/compile.h"
#include "core/model/model.h"

namespace rotordem::api {

using Issue = core::CompileIssue;

template <class T>
struct LoadResult {
  std::optional<T> value;                    // set iff errors is empty
  std::shared_ptr<const core::Model> model;  // compiled model (scene and job loaders only)
  std::vector<Issue> errors;
  std::vector<Issue> warnings;
  bool ok() const { return errors.empty(); }
};

}  // namespace rotordem::api
