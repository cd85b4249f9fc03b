#include "server/http/auth.h"

#include <boost/asio/ip/address.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <system_error>

#include "server/http/config.h"
#include "server/http/sha256.h"

namespace rotordem::server {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxNameLength = 64;
constexpr std::size_t kMaxTokenLength = 4096;  // a presented token longer than this is invalid
constexpr std::size_t kGeneratedTokenBytes = 32;
constexpr std::string_view kRealm = "rotordem";

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::array<std::uint8_t, 32>> parse_digest(const std::string& hex) {
  if (hex.size() != 64) return std::nullopt;
  std::array<std::uint8_t, 32> digest{};
  for (std::size_t i = 0; i < 32; ++i) {
    const int hi = hex_digit(hex[2 * i]);
    const int lo = hex_digit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    digest[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return digest;
}

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > kMaxNameLength) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.' || c == '@';
    if (!ok) return false;
  }
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool iequals_ascii(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c + 32) : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

Problem unauthorized(const std::string& detail, bool invalid_token) {
  Problem p = make_problem("unauthorized", detail);
  std::string challenge = "Bearer realm=\"" + std::string(kRealm) + "\"";
  if (invalid_token) challenge += ", error=\"invalid_token\"";
  p.headers.emplace_back("WWW-Authenticate", challenge);
  return p;
}

}  // namespace

std::string_view to_string(Scope scope) {
  switch (scope) {
    case Scope::read:
      return "read";
    case Scope::submit:
      return "submit";
    case Scope::admin:
      return "admin";
    case Scope::worker:
      return "worker";
  }
  return "unknown";
}

std::optional<Scope> parse_scope(std::string_view text) {
  for (const Scope s : {Scope::read, Scope::submit, Scope::admin, Scope::worker}) {
    if (to_string(s) == text) return s;
  }
  return std::nullopt;
}

std::optional<TokenSet> TokenSet::parse(std::string_view text, const std::string& where,
                                        std::vector<std::string>& errors) {
  const std::size_t errors_before = errors.size();
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    errors.push_back(where + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
    return std::nullopt;
  }
  const auto error = [&](const std::string& pointer, const std::string& message) {
    errors.push_back(where + ": " + pointer + ": " + message);
  };
  if (!doc.is_object()) {
    error("(document)", "must be an object {\"tokens\": [...]}");
    return std::nullopt;
  }
  for (const auto& [key, value] : doc.items()) {
    if (key != "tokens") error("/" + key, "unknown key (the file has one key, \"tokens\")");
  }
  if (!doc.contains("tokens") || !doc["tokens"].is_array() || doc["tokens"].empty()) {
    error("/tokens", "must be a non-empty array of {\"name\", \"scopes\", \"sha256\"}");
    return std::nullopt;
  }
  std::vector<ApiToken> tokens;
  std::set<std::string> names;
  std::set<std::array<std::uint8_t, 32>> digests;
  for (std::size_t i = 0; i < doc["tokens"].size(); ++i) {
    const json& entry = doc["tokens"][i];
    const std::string at = "/tokens/" + std::to_string(i);
    if (!entry.is_object()) {
      error(at, "must be an object {\"name\", \"scopes\", \"sha256\"}");
      continue;
    }
    ApiToken token;
    bool ok = true;
    for (const auto& [key, value] : entry.items()) {
      if (key != "name" && key != "scopes" && key != "sha256") {
        error(at + "/" + key, "unknown key (an entry has name, scopes, sha256)");
        ok = false;
      }
    }
    if (!entry.contains("name") || !entry["name"].is_string() ||
        !valid_name(entry["name"].get<std::string>())) {
      error(at + "/name", "must be 1 to 64 characters of A-Z a-z 0-9 - _ . @");
      ok = false;
    } else {
      token.name = entry["name"].get<std::string>();
      if (!names.insert(token.name).second) {
        error(at + "/name", "\"" + token.name + "\" is used by an earlier entry (names own jobs)");
        ok = false;
      }
    }
    if (!entry.contains("scopes") || !entry["scopes"].is_array() || entry["scopes"].empty()) {
      error(at + "/scopes", "must be a non-empty array of \"read\", \"submit\", \"admin\", \"worker\"");
      ok = false;
    } else {
      for (std::size_t k = 0; k < entry["scopes"].size(); ++k) {
        const json& s = entry["scopes"][k];
        const auto scope = s.is_string() ? parse_scope(s.get<std::string>()) : std::nullopt;
        if (!scope) {
          error(at + "/scopes/" + std::to_string(k),
                "unknown scope " + s.dump() + "; scopes: read, submit, admin, worker");
          ok = false;
        } else {
          token.scopes.push_back(*scope);
        }
      }
    }
    const auto digest = entry.contains("sha256") && entry["sha256"].is_string()
                            ? parse_digest(entry["sha256"].get<std::string>())
                            : std::nullopt;
    if (!digest) {
      error(at + "/sha256",
            "must be the 64 hex digits of the token's SHA-256 (rotordem token-hash), not the "
            "token");
      ok = false;
    } else {
      token.digest = *digest;
      if (!digests.insert(*digest).second) {
        error(at + "/sha256", "the same token as an earlier entry");
        ok = false;
      }
    }
    if (ok) tokens.push_back(std::move(token));
  }
  if (errors.size() != errors_before) return std::nullopt;
  return TokenSet(std::move(tokens));
}

std::optional<TokenSet> TokenSet::load(const std::filesystem::path& file,
                                       std::vector<std::string>& errors) {
  const std::string where = "--tokens " + file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    errors.push_back(where + ": cannot read the file: " +
                     std::error_code(errno, std::generic_category()).message());
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), where, errors);
}

const ApiToken* TokenSet::find(std::string_view token) const {
  const std::array<std::uint8_t, 32> digest = sha256(token);
  const ApiToken* found = nullptr;
  for (const ApiToken& t : tokens_) {
    unsigned diff = 0;
    for (std::size_t i = 0; i < digest.size(); ++i) diff |= unsigned{t.digest[i]} ^ digest[i];
    // Branch-free select: every entry is compared whether or not one matched already.
    const bool match = diff == 0;
    found = match ? &t : found;
  }
  return found;
}

bool Principal::has(Scope scope) const {
  for (const Scope s : scopes) {
    if (s == scope || s == Scope::admin) return true;
  }
  return false;
}

std::optional<Scope> required_scope(std::string_view route, http::verb method) {
  const bool safe = method == http::verb::get || method == http::verb::head;
  if (route == "/metrics") return Scope::admin;
  if (route.starts_with("/v1/worker/")) return Scope::worker;
  if (route == "/v1/openapi.json" || route.starts_with("/v1/problems/") ||
      route.starts_with("/v1/examples")) {
    return std::nullopt;  // documentation and the bundled example documents
  }
  if (route.starts_with("/v1/")) return safe ? Scope::read : Scope::submit;
  // Outside /v1 (probes, the dashboard's static files): public to read; anything else that
  // changes state needs a token.
  if (safe) return std::nullopt;
  return Scope::submit;
}

std::variant<Principal, Problem> authenticate(const Request& request, const TokenSet* tokens,
                                              std::optional<Scope> needed) {
  if (tokens == nullptr) return Principal{"", {Scope::admin}};
  const auto field = request.find(http::field::authorization);
  if (field == request.end() && needed) {
    return unauthorized("this request needs an API token: send Authorization: Bearer <token>",
                        false);
  }
  // Public routes never answer 401, whatever is sent.
  if (field == request.end() || !needed) return Principal{};
  const std::string_view value = trim(field->value());
  const auto space = value.find(' ');
  if (space == std::string_view::npos || !iequals_ascii(value.substr(0, space), "Bearer")) {
    return unauthorized("the Authorization header must be \"Bearer <token>\"", true);
  }
  const std::string_view token = trim(value.substr(space + 1));
  const ApiToken* entry =
      token.empty() || token.size() > kMaxTokenLength ? nullptr : tokens->find(token);
  if (entry == nullptr) return unauthorized("the API token is not valid", true);
  Principal principal{entry->name, entry->scopes};
  if (needed && !principal.has(*needed)) {
    Problem p =
        make_problem("forbidden", "the token \"" + entry->name + "\" lacks the scope \"" +
                                      std::string(to_string(*needed)) + "\" this request needs");
    p.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"" + std::string(kRealm) +
                                                   "\", error=\"insufficient_scope\", scope=\"" +
                                                   std::string(to_string(*needed)) + "\"");
    p.extensions["scope"] = std::string(to_string(*needed));
    return p;
  }
  return principal;
}

bool is_loopback_host(const std::string& host) {
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(host, ec);
  return !ec && address.is_loopback();
}

std::vector<std::string> apply_security_options(ServerConfig& config) {
  std::vector<std::string> errors;
  if (!config.tokens_file.empty()) {
    if (config.insecure_no_auth) {
      errors.push_back("--tokens and --insecure-no-auth contradict each other: give one of them");
    }
    if (auto tokens = TokenSet::load(config.tokens_file, errors)) {
      config.tokens = std::make_shared<const TokenSet>(std::move(*tokens));
    }
  } else if (!config.insecure_no_auth && !is_loopback_host(config.listen_host)) {
    errors.push_back("--listen " + config.listen_host +
                     " is not a loopback address: anyone who reaches it could run and cancel "
                     "jobs. Give --tokens FILE (API tokens; see rotordem token-hash), or "
                     "--insecure-no-auth when a proxy in front authenticates every request");
  }
  return errors;
}

int token_hash_main(int argc, char** argv) {
  bool generate = false;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--generate") {
      generate = true;
    } else if (arg == "--help" || arg == "-h") {
      std::cout << "Usage: rotordem token-hash [--generate]\n\n"
                   "Prints the SHA-256 (64 hex digits) of an API token for the \"sha256\" of an\n"
                   "entry of the tokens file (rotordem serve --tokens FILE). The token is read\n"
                   "from stdin (one line; the line break is not part of it). With --generate, a\n"
                   "new random token (32 bytes from the system's random source, hex) is made\n"
                   "and printed on the first line, its SHA-256 on the second.\n"
                   "Same as: printf %s \"$TOKEN\" | sha256sum\n";
      return 0;
    } else {
      std::cerr << "rotordem token-hash: unexpected argument \"" << arg
                << "\" (see rotordem token-hash --help)\n";
      return 2;
    }
  }
  std::string token;
  if (generate) {
    std::random_device random;  // /dev/urandom on Linux
    static constexpr char kHex[] = "0123456789abcdef";
    for (std::size_t i = 0; i < kGeneratedTokenBytes; ++i) {
      const auto byte = static_cast<unsigned>(random()) & 0xffu;
      token += kHex[byte >> 4];
      token += kHex[byte & 0xf];
    }
    std::cout << token << '\n';
  } else {
    if (!std::getline(std::cin, token) || token.empty()) {
      std::cerr << "rotordem token-hash: no token on stdin (or use --generate)\n";
      return 2;
    }
    if (!token.empty() && token.back() == '\r') token.pop_back();
  }
  std::cout << sha256_hex(token) << '\n';
  return 0;
}

}  // namespace rotordem::server
