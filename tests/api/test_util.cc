#include "tests/api/test_util.h"

#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rotordem::api::testing {

std::filesystem::path source_path(std::string_view relative) {
  return std::filesystem::path(ROTORDEM_SOURCE_DIR) / relative;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json read_json(const std::filesystem::path& path) {
  return nlohmann::json::parse(read_text(path));
}

bool contains_ignoring_case(std::string_view haystack, std::string_view needle) {
  const auto lower = [](std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
  };
  return lower(haystack).find(lower(needle)) != std::string::npos;
}

std::string format_issues(const std::vector<Issue>& issues) {
  std::string out;
  for (const Issue& issue : issues) out += "  " + issue.pointer + ": " + issue.message + "\n";
  return out.empty() ? "  (none)\n" : out;
}

bool has_issue(const std::vector<Issue>& issues, std::string_view pointer,
               std::string_view fragment) {
  return std::any_of(issues.begin(), issues.end(), [&](const Issue& issue) {
    return issue.pointer == pointer && contains_ignoring_case(issue.message, fragment);
  });
}

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "rotordem_api_XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

std::vector<std::string> TempDir::entries() const {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(path_)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace rotordem::api::testing
