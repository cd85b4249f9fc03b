#include "server/cli_args.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace rotordem::cli {

std::optional<std::string> ParsedArgs::get(const std::string& name) const {
  auto it = values.find(name);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

std::optional<double> ParsedArgs::number(const std::string& name) {
  const auto text = get(name);
  if (!text) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (text->empty() || *end != '\0' || !std::isfinite(v)) {
    errors.push_back("--" + name + ": expected a finite number, got \"" + *text + "\"");
    return std::nullopt;
  }
  return v;
}

std::optional<int> ParsedArgs::integer(const std::string& name, int min_value) {
  const auto text = get(name);
  if (!text) return std::nullopt;
  char* end = nullptr;
  const long v = std::strtol(text->c_str(), &end, 10);
  if (text->empty() || *end != '\0' || v < min_value || v > 1000000000L) {
    errors.push_back("--" + name + ": expected an integer >= " + std::to_string(min_value) +
                     ", got \"" + *text + "\"");
    return std::nullopt;
  }
  return static_cast<int>(v);
}

ParsedArgs parse_args(int argc, char** argv, int first, const std::vector<OptionSpec>& specs) {
  ParsedArgs out;
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      out.help = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0 || arg.size() == 2) {
      out.positional.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2), value;
    bool inline_value = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    const OptionSpec* spec = nullptr;
    for (const OptionSpec& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (!spec) {
      out.errors.push_back("unknown option --" + name);
      continue;
    }
    if (spec->value_name.empty()) {
      if (inline_value) out.errors.push_back("--" + name + " takes no value");
      out.values[name] = "";
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) {
        out.errors.push_back("--" + name + " needs a value (" + spec->value_name + ")");
        continue;
      }
      value = argv[++i];
    }
    out.values[name] = value;
  }
  return out;
}

std::string usage(const std::string& synopsis, const std::string& description,
                  const std::vector<OptionSpec>& specs) {
  std::ostringstream os;
  os << "Usage: " << synopsis << "\n\n" << description << "\n";
  if (!specs.empty()) {
    os << "\nOptions:\n";
    for (const OptionSpec& s : specs) {
      std::string left = "  --" + s.name + (s.value_name.empty() ? "" : " " + s.value_name);
      if (left.size() < 30) left.resize(30, ' ');
      else left += "\n" + std::string(30, ' ');
      os << left << s.help << "\n";
    }
    os << "  --help                      this text\n";
  }
  return os.str();
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

}  // namespace rotordem::cli
