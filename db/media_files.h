#pragma once
// The incidents' media files beside the database (docs/evidence.md): flat
// names the store makes itself, so a name from the database or a request can
// be checked to be one of them and never a path.
#include <cstdint>
#include <string>
#include <vector>

namespace skywatch::db {

// "i<incident>-<camera>-<kind>-<16 hex>.<extension>", the camera and kind
// reduced to [A-Za-z0-9_] (std::invalid_argument for a bad extension).
std::string MediaFileName(std::int64_t incident, const std::string& camera, const std::string& kind,
                          const std::string& extension);

// True for a plain name of [A-Za-z0-9._-] not starting with '.' (no
// separators, no "..").
bool IsPlainFileName(const std::string& name);

// The regular files of `dir` (names only); none when it does not exist.
std::vector<std::string> ListFiles(const std::string& dir);

}  // namespace skywatch::db
