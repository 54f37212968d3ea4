#include "server/http/static_files.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/io/json_text.h"

namespace skywatch::server {

namespace fs = std::filesystem;

namespace {
constexpr std::uintmax_t kMaxFileBytes = 64u << 20;

StaticFile Error(int status, const std::string& message) {
  return {status, "application/json", DumpJson(nlohmann::json{{"error", message}})};
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

std::string ContentTypeFor(const std::string& path) {
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".ico", "image/x-icon"},
      {".webp", "image/webp"},
      {".wasm", "application/wasm"},
      {".woff", "font/woff"},
      {".woff2", "font/woff2"},
      {".ttf", "font/ttf"},
      {".txt", "text/plain; charset=utf-8"},
      {".yaml", "application/yaml"},
  };
  const auto dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) {
    return "application/octet-stream";
  }
  std::string ext = path.substr(dot);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto it = kTypes.find(ext);
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

std::optional<std::string> DecodeUrlPath(const std::string& path) {
  std::string out;
  out.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    char c = path[i];
    if (c == '%') {
      if (i + 2 >= path.size()) return std::nullopt;
      const int hi = HexValue(path[i + 1]);
      const int lo = HexValue(path[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    }
    if (c == '\0') return std::nullopt;
    out.push_back(c);
  }
  return out;
}

StaticFiles::StaticFiles(std::string root) : root_(std::move(root)) {}

StaticFile StaticFiles::Get(const std::string& raw_path) const {
  const auto path = DecodeUrlPath(raw_path);
  if (!path || path->empty() || (*path)[0] != '/') return Error(400, "malformed path");
  if (path->find('\\') != std::string::npos) return Error(400, "malformed path");
  // Reject any ".." segment outright (before any normalisation).
  std::stringstream segments(*path);
  for (std::string segment; std::getline(segments, segment, '/');) {
    if (segment == "..") return Error(400, "path traversal rejected");
  }
  if (root_.empty()) return Error(404, "no web console configured (serve --web DIR)");
  std::error_code ec;
  const fs::path root = fs::canonical(root_, ec);
  if (ec) return Error(404, "web console folder not found");
  fs::path file = root / fs::path(path->substr(1));
  if (fs::is_directory(file, ec)) file /= "index.html";
  const fs::path resolved = fs::canonical(file, ec);
  if (ec || !fs::is_regular_file(resolved, ec)) return Error(404, "not found: " + *path);
  // Symlinks that point outside the root are refused as well.
  const auto rel = resolved.lexically_relative(root);
  if (rel.empty() || *rel.begin() == "..") return Error(403, "outside the web console folder");
  const auto size = fs::file_size(resolved, ec);
  if (ec || size > kMaxFileBytes) return Error(403, "file too large");
  std::ifstream in(resolved, std::ios::binary);
  std::string body(static_cast<std::size_t>(size), '\0');
  if (!in.read(body.data(), static_cast<std::streamsize>(size))) return Error(404, "unreadable");
  return {200, ContentTypeFor(resolved.string()), std::move(body)};
}

}  // namespace skywatch::server
