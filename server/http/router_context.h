// Router::Context, the parsed request a handler sees; shared by router.cc and the handlers in
// router_live.cc (partial results, examples, the dashboard).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/http/router.h"

namespace rotordem::server {

struct Router::Context {
  const Request& request;
  std::string path;
  std::vector<std::pair<std::string, std::string>> query;
  std::map<std::string, std::string> params;  // "{id}" -> value
  std::string route;

  const std::string& param(const std::string& name) const { return params.at(name); }
  std::string_view header(http::field field) const {
    const auto it = request.find(field);
    return it == request.end() ? std::string_view() : std::string_view(it->value());
  }
  bool head() const { return request.method() == http::verb::head; }
};

}  // namespace rotordem::server
