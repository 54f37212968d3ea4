#include "db/media_files.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>

namespace skywatch::db {
namespace {

std::string Reduced(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    out += ok ? c : '_';
    if (out.size() >= 32) break;
  }
  return out.empty() ? "_" : out;
}

std::uint64_t Unique() {
  static std::atomic<std::uint64_t> counter{std::random_device{}()};
  static const std::uint64_t seed =
      (std::uint64_t{std::random_device{}()} << 32) ^ std::random_device{}();
  return (counter++ * 0x9E3779B97F4A7C15ull) ^ seed;
}

}  // namespace

std::string MediaFileName(std::int64_t incident, const std::string& camera, const std::string& kind,
                          const std::string& extension) {
  if (extension.empty() || extension.size() > 8)
    throw std::invalid_argument("media extension must be 1..8 characters");
  for (char c : extension)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')))
      throw std::invalid_argument("media extension must be [a-z0-9]: " + extension);
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(Unique()));
  return "i" + std::to_string(incident) + "-" + Reduced(camera) + "-" + Reduced(kind) + "-" + hex +
         "." + extension;
}

bool IsPlainFileName(const std::string& name) {
  if (name.empty() || name.size() > 255 || name[0] == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::vector<std::string> ListFiles(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file(ec)) names.push_back(entry.path().filename().string());
  }
  return names;
}

}  // namespace skywatch::db
