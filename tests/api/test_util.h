// Helpers shared by the API tests: source-tree paths, files, issue formatting, temp dirs.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "api/load_result.h"

namespace rotordem::api::testing {

std::filesystem::path source_path(std::string_view relative);  // under the source tree
std::string read_text(const std::filesystem::path& path);
nlohmann::json read_json(const std::filesystem::path& path);

bool contains_ignoring_case(std::string_view haystack, std::string_view needle);
// "pointer: message" lines, for failure messages.
std::string format_issues(const std::vector<Issue>& issues);
// Whether `issues` has one at exactly `pointer` whose message contains `fragment` (any case).
bool has_issue(const std::vector<Issue>& issues, std::string_view pointer,
               std::string_view fragment);

// A fresh directory under the system temp directory, removed with its content.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::vector<std::string> entries() const;  // file names in the directory, sorted

 private:
  std::filesystem::path path_;
};

}  // namespace rotordem::api::testing
