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

std::optional<nlohmann::json> parse_json_text(std::string_view text, std::vector<Issue>& errors) {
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
