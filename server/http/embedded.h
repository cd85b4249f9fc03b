// Files compiled into the binary at build time (server/http/embed_files.cmake): the bundled
// examples (api/examples/*.json, GET /v1/examples) and the dashboard (GET /, /dashboard/...).
#pragma once

#include <span>
#include <string_view>

namespace rotordem::server {

struct EmbeddedFile {
  std::string_view name;          // file name ("adiletta_sweep.json", "app.js")
  std::string_view content_type;  // from the extension
  std::string_view bytes;
};

std::span<const EmbeddedFile> example_files();
std::string_view example_files_not_built_reason();

// Empty, with a reason, when the build had no npm (or `npm ci` failed): GET / says so.
std::span<const EmbeddedFile> dashboard_files();
std::string_view dashboard_files_not_built_reason();

}  // namespace rotordem::server
