#pragma once
// Bearer tokens with roles (docs/server.md). Secrets are never stored: the
// store keeps SHA-256 hex of each token. The spec's rule: when
// SKYWATCH_ADMIN_TOKEN is set at start it is an admin token; otherwise the
// first start creates an admin token and writes it to a file (mode 0600).
#include <optional>
#include <string>

#include "db/store.h"

namespace skywatch::server {

enum class Role { kNone = -1, kViewer = 0, kOperator = 1, kAdmin = 2 };

std::optional<Role> ParseRole(const std::string& name);
std::string RoleName(Role role);

struct Principal {
  Role role = Role::kNone;
  std::string name;  // for the audit log, e.g. "token 3 (console)"
};

// 32 random bytes from the OS, hex encoded (64 characters).
std::string GenerateToken();

class Auth {
 public:
  // `env_admin_token`: the value of SKYWATCH_ADMIN_TOKEN, if set.
  Auth(db::Store& store, std::optional<std::string> env_admin_token);

  std::optional<Principal> Authenticate(const std::string& token) const;

  // Without an environment token and without any live admin token in the
  // store, creates one and writes it to `token_file`; returns the path written
  // (nullopt when nothing was created).
  std::optional<std::string> EnsureAdminToken(const std::string& token_file, double now);

  // Creates a token (returns the secret, shown once) and its id.
  std::pair<std::string, std::int64_t> CreateToken(Role role, const std::string& label, double now);

 private:
  db::Store& store_;
  std::optional<std::string> env_admin_hash_;
};

}  // namespace skywatch::server
