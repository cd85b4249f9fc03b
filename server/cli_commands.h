// The rotordem CLI commands. Each returns the process exit code:
//   0 success, 1 invalid input (every error printed with its JSON Pointer or option name),
//   2 usage error, 3 the run diverged (the result is still written, with the reason),
//   4 an output file could not be written.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "api/load_result.h"
#include "core/model/scene.h"

namespace rotordem::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInvalidInput = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitDiverged = 3;
inline constexpr int kExitOutput = 4;

int simulate_main(int argc, char** argv);
int sweep_main(int argc, char** argv);
int validate_main(int argc, char** argv);

// Whole file into a string; nullopt (and a message on stderr) when it cannot be read.
std::optional<std::string> read_text_file(const std::string& path);

// Every issue of `file` on stderr, one line each with its JSON Pointer; `kind` is "error" or
// "warning".
void print_issues(const std::string& file, const std::vector<api::Issue>& issues, const char* kind);

// Every usage error as "rotordem COMMAND: ..." and the --help hint on stderr; true when there was
// any (the command then exits kExitUsage).
bool report_usage_errors(const std::vector<std::string>& errors, const char* command);

// The scene file at `path` read and compiled, its warnings printed; nullopt (the file unreadable,
// or its errors printed) when it cannot be used (the command then exits kExitInvalidInput).
std::optional<api::LoadResult<core::Scene>> load_scene_file(const std::string& path);

}  // namespace rotordem::cli
