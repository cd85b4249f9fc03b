// Bearer API tokens, scopes and job ownership (README "The service", section "Tokens").
//
// The operator gives a tokens file (--tokens FILE, key "tokens"):
//   {"tokens": [{"name": "lab-dashboard", "scopes": ["read"], "sha256": "<64 hex digits>"}]}
// `sha256` is the SHA-256 of the token's bytes (`rotordem token-hash`, or
// `printf %s "$TOKEN" | sha256sum`): the file holds no token. A request sends
// `Authorization: Bearer <token>`; the presented token is hashed and compared with every entry
// in constant time.
//
// Scopes: read (GET/HEAD on /v1/jobs...), submit (POST /v1/jobs, cancel and delete), admin
// (every job, not only the token's own, and GET /metrics; implies read, submit and worker),
// worker (POST /v1/worker/...: a `rotordem worker`'s shard results, broker.h; nothing else). Public:
// /livez, /readyz, /v1/openapi.json, /v1/problems/{slug}, /v1/examples[/{name}] and every GET
// outside /v1 except /metrics (the dashboard's page and assets).
//
// A job belongs to the token that submitted it (its name is stored as the job's owner). A job
// of another owner is answered 404 exactly as a job that does not exist, so that ids cannot
// be probed; admin tokens see every job.
//
// Off (no tokens file): every request acts as an anonymous admin, jobs have no owner. The
// server refuses to start off when it listens on a non-loopback address, unless
// --insecure-no-auth (key "insecure_no_auth") says so (a proxy in front authenticates).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "server/http/http_types.h"
#include "server/http/problem.h"

namespace rotordem::server {

struct ServerConfig;

enum class Scope { read, submit, admin, worker };

std::string_view to_string(Scope scope);
std::optional<Scope> parse_scope(std::string_view text);

struct ApiToken {
  std::string name;
  std::array<std::uint8_t, 32> digest{};  // SHA-256 of the token
  std::vector<Scope> scopes;
};

class TokenSet {
 public:
  // Parses a tokens file's text; every error names its JSON Pointer into `where`.
  static std::optional<TokenSet> parse(std::string_view text, const std::string& where,
                                       std::vector<std::string>& errors);
  static std::optional<TokenSet> load(const std::filesystem::path& file,
                                      std::vector<std::string>& errors);
  explicit TokenSet(std::vector<ApiToken> tokens) : tokens_(std::move(tokens)) {}

  // The entry whose digest is SHA-256(token), or null. Compares with every entry, in time
  // independent of where (or whether) the digests differ.
  const ApiToken* find(std::string_view token) const;
  std::size_t size() const { return tokens_.size(); }

 private:
  std::vector<ApiToken> tokens_;
};

// Who sends a request.
struct Principal {
  std::string name;           // the token's name; "" with authentication off
  std::vector<Scope> scopes;  // with authentication off: admin
  bool has(Scope scope) const;
  bool admin() const { return has(Scope::admin); }
  // The owner a job it submits gets, and whether it may see a job of `owner`.
  const std::string& owner() const { return name; }
  bool may_see(std::string_view owner) const { return admin() || owner == name; }
};

// The scope a request on a route (its pattern, e.g. "/v1/jobs/{id}") needs; nullopt = public.
std::optional<Scope> required_scope(std::string_view route, http::verb method);

// The request's principal, or the 401/403 problem to answer. `tokens` null: authentication is
// off and every request is an anonymous admin.
std::variant<Principal, Problem> authenticate(const Request& request, const TokenSet* tokens,
                                              std::optional<Scope> needed);

// After the options are parsed: loads config.tokens_file into config.tokens and applies the
// rules of the listening address (non-loopback needs tokens or insecure_no_auth). Returns the
// errors, each naming the option.
std::vector<std::string> apply_security_options(ServerConfig& config);

bool is_loopback_host(const std::string& host);

// `rotordem token-hash`: the SHA-256 of a token read from stdin (or, with --generate, of a new
// random token, printed with it). Returns the exit status.
int token_hash_main(int argc, char** argv);

}  // namespace rotordem::server
