// libFuzzer target: the job and scene JSON loaders (api::load_job_text, api::load_scene_text)
// and the cost estimate POST /v1/jobs runs on an accepted job.
//
// Besides "no crash, no sanitizer report", it checks the loaders' contract: a document either
// loads (a value, a compiled model, no error) or is rejected with at least one error, each with
// a message and a JSON Pointer ("" or starting with '/'). A violation aborts (a finding).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "api/job_json.h"
#include "api/scene_json.h"
#include "core/study/sweep.h"

namespace {

template <class Result>
void check_contract(const Result& r, const char* loader) {
  const auto fail = [loader](const char* why) {
    std::fprintf(stderr, "%s: contract violated: %s\n", loader, why);
    std::abort();
  };
  if (r.ok() && (!r.value || !r.model)) fail("accepted without a value or a model");
  if (!r.ok() && r.value) fail("rejected with a value");
  if (r.ok() && !r.warnings.empty() && r.warnings.front().message.empty()) fail("empty warning");
  for (const auto& e : r.errors) {
    if (e.message.empty()) fail("an error without a message");
    if (!e.pointer.empty() && e.pointer.front() != '/') fail("an error pointer not a JSON Pointer");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rotordem::api::JobLimits limits;
  limits.max_speeds = 64;  // keeps one input's work small; the limit logic is still exercised
  const auto job = rotordem::api::load_job_text(text, limits);
  check_contract(job, "load_job_text");
  if (job.ok()) (void)rotordem::core::estimate_cost(*job.value, *job.model);
  const auto scene = rotordem::api::load_scene_text(text);
  check_contract(scene, "load_scene_text");
  return 0;
}
