#include "api/json_text.h"

#include <string>

#include "api/detail/json_fields.h"

namespace rotordem::api {

namespace {

using nlohmann::json;

constexpr int kNumberOverflowId = 406;  // nlohmann::json out_of_range.406

// A SAX handler that only tracks where the parser is, so that the error can be located. It is
// run on failure only: the happy path is the ordinary DOM parse.
class PointerTracker {
 public:
  bool null() { return value_done(); }
  bool boolean(bool /*b*/) { return value_done(); }
  bool number_integer(json::number_integer_t /*n*/) { return value_done(); }
  bool number_unsigned(json::number_unsigned_t /*n*/) { return value_done(); }
  bool number_float(json::number_float_t /*x*/, const std::string& /*s*/) { return value_done(); }
  bool string(std::string& /*s*/) { return value_done(); }
  bool binary(json::binary_t& /*b*/) { return value_done(); }
  bool start_object(std::size_t /*n*/) {
    frames_.push_back({});
    return true;
  }
  bool key(std::string& k) {
    frames_.back().key = k;
    frames_.back().has_key = true;
    return true;
  }
  bool end_object() { return container_done(); }
  bool start_array(std::size_t /*n*/) {
    frames_.push_back({.is_array = true});
    return true;
  }
  bool end_array() { return container_done(); }
  bool parse_error(std::size_t /*position*/, const std::string& last_token,
                   const json::exception& e) {
    issue_.pointer = current_pointer();
    std::string what = e.what();
    const auto end_of_id = what.find("] ");
    if (end_of_id != std::string::npos) what.erase(0, end_of_id + 2);
    issue_.message = e.id == kNumberOverflowId
                         ? "must be a finite number, got " + last_token + " (overflows a double)"
                         : "invalid JSON: " + what;
    return false;
  }

  const Issue& issue() const { return issue_; }

 private:
  struct Frame {
    bool is_array = false;
    std::size_t count = 0;  // values completed so far (arrays)
    bool has_key = false;
    std::string key{};  // the current key (objects)
  };

  bool value_done() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().count;
    return true;
  }
  bool container_done() {
    frames_.pop_back();
    return value_done();
  }
  std::string current_pointer() const {
    std::string pointer;
    for (const Frame& f : frames_) {
      if (f.is_array) {
        pointer = detail::child_pointer(pointer, f.count);
      } else if (f.has_key) {
        pointer = detail::child_pointer(pointer, f.key);
      }
    }
    return pointer;
  }

  std::vector<Frame> frames_;
  Issue issue_;
};

}  // namespace

std::optional<std::size_t> find_excess_nesting(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if (c == ']' || c == '}') {
      --depth;  // unbalanced text is the parser's to report
    }
  }
  return std::nullopt;
}

Issue excess_nesting_issue(std::size_t offset, int max_depth) {
  return {"", "arrays and objects nested deeper than " + std::to_string(max_depth) +
                  " levels (at byte offset " + std::to_string(offset) + ")"};
}

std::optional<nlohmann::json> parse_json_text(std::string_view text, std::vector<Issue>& errors) {
  if (const auto offset = find_excess_nesting(text)) {
    errors.push_back(excess_nesting_issue(*offset));
    return std::nullopt;
  }
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::exception&) {
    PointerTracker tracker;
    json::sax_parse(text.begin(), text.end(), &tracker);
    errors.push_back(tracker.issue());
    return std::nullopt;
  }
}

}  // namespace rotordem::api
