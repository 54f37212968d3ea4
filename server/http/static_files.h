#pragma once
// The web console's static files, served from one folder. Targets are
// percent-decoded and must stay inside the folder: any "..", backslash, NUL or
// a resolved path outside the root (symlinks included) is rejected.
#include <optional>
#include <string>

namespace skywatch::server {

struct StaticFile {
  int status = 200;  // 200, 400, 403, 404
  std::string content_type;
  std::string body;  // the file, or a JSON error
};

// Content type by file extension ("application/octet-stream" if unknown).
std::string ContentTypeFor(const std::string& path);

// Percent-decodes a URL path; nullopt for malformed escapes or a NUL byte.
std::optional<std::string> DecodeUrlPath(const std::string& path);

class StaticFiles {
 public:
  explicit StaticFiles(std::string root);  // empty root: no console configured
  // `path`: the request target's path (no query), starting with '/'.
  StaticFile Get(const std::string& path) const;

 private:
  std::string root_;
};

}  // namespace skywatch::server
