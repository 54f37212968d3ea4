#include "server/http/auth.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "db/sha256.h"
#include "engine/core/error.h"

namespace skywatch::server {

std::optional<Role> ParseRole(const std::string& name) {
  if (name == "viewer") return Role::kViewer;
  if (name == "operator") return Role::kOperator;
  if (name == "admin") return Role::kAdmin;
  return std::nullopt;
}

std::string RoleName(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
    case Role::kAdmin:
      return "admin";
    case Role::kNone:
      break;
  }
  return "none";
}

std::string GenerateToken() {
  unsigned char bytes[32];
  std::ifstream random("/dev/urandom", std::ios::binary);
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof(bytes))) {
    throw std::runtime_error("cannot read /dev/urandom for a token");
  }
  static const char kHex[] = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) {
    token.push_back(kHex[b >> 4]);
    token.push_back(kHex[b & 15]);
  }
  return token;
}

namespace {
// Compares hashes without an early exit, so timing says nothing about them.
bool SameHash(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}
}  // namespace

Auth::Auth(db::Store& store, std::optional<std::string> env_admin_token) : store_(store) {
  if (env_admin_token && !env_admin_token->empty()) {
    env_admin_hash_ = db::Sha256Hex(*env_admin_token);
  }
}

std::optional<Principal> Auth::Authenticate(const std::string& token) const {
  if (token.empty() || token.size() > 512) return std::nullopt;
  const std::string hash = db::Sha256Hex(token);
  if (env_admin_hash_ && SameHash(hash, *env_admin_hash_)) {
    return Principal{Role::kAdmin, "SKYWATCH_ADMIN_TOKEN"};
  }
  const auto record = store_.FindToken(hash);  // looked up by hash: an index, no secret compare
  if (!record) return std::nullopt;
  const auto role = ParseRole(record->role);
  if (!role) return std::nullopt;
  return Principal{*role, "token " + std::to_string(record->id) +
                              (record->label.empty() ? "" : " (" + record->label + ")")};
}

std::pair<std::string, std::int64_t> Auth::CreateToken(Role role, const std::string& label,
                                                       double now) {
  const std::string token = GenerateToken();
  const auto id = store_.AddToken(db::Sha256Hex(token), RoleName(role), label, now);
  return {token, id};
}

std::optional<std::string> Auth::EnsureAdminToken(const std::string& token_file, double now) {
  if (env_admin_hash_) return std::nullopt;
  for (const auto& token : store_.Tokens()) {
    if (!token.revoked && token.role == "admin") return std::nullopt;
  }
  const auto [token, id] = CreateToken(Role::kAdmin, "initial admin", now);
  // Written before anyone can use it: created 0600, temporary name, rename.
  const std::string tmp = token_file + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) {
    store_.RevokeToken(id, now);
    throw InputError(token_file + ": cannot write the admin token file");
  }
  const std::string text = token + "\n";
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  if (!ok || std::rename(tmp.c_str(), token_file.c_str()) != 0) {
    std::remove(tmp.c_str());
    store_.RevokeToken(id, now);
    throw InputError(token_file + ": cannot write the admin token file");
  }
  store_.Audit("server", "token.create", "initial admin token " + std::to_string(id), now);
  return token_file;
}

}  // namespace skywatch::server
