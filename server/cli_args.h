// A small command-line option parser for the rotordem CLI (no dependency for a dozen flags).
//
// Options are "--name value" or "--name=value" (or flags without a value); positional
// arguments are collected in order. Every problem is reported with the option's name.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rotordem::cli {

struct OptionSpec {
  std::string name;         // without the leading dashes
  std::string value_name;   // empty: a flag without a value
  std::string help;
};

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;  // flags map to ""
  bool help = false;
  std::vector<std::string> errors;

  bool has(const std::string& name) const { return values.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  // Number parsing with an error naming the option; nullopt when absent or invalid.
  std::optional<double> number(const std::string& name);
  std::optional<int> integer(const std::string& name, int min_value);
};

ParsedArgs parse_args(int argc, char** argv, int first, const std::vector<OptionSpec>& specs);

// "Usage: ...\n\n<description>\n\nOptions:\n  --name VALUE  help\n..."
std::string usage(const std::string& synopsis, const std::string& description,
                  const std::vector<OptionSpec>& specs);

// Comma-separated list.
std::vector<std::string> split_list(const std::string& text);

}  // namespace rotordem::cli
