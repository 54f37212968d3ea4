#pragma once
// A POSIX ustar archive in memory: the incident export (docs/evidence.md),
// so a hand-over is one file any `tar` (or 7-Zip, or Python's tarfile)
// unpacks. Regular files only, names up to 100 bytes (ASCII).
#include <cstdint>
#include <string>

namespace skywatch::server {

class TarWriter {
 public:
  // Appends one file; std::invalid_argument for a name that is empty, longer
  // than 100 bytes, absolute or containing "..".
  void Add(const std::string& name, const std::string& data, std::int64_t mtime);
  // The archive with its two zero end blocks (the writer can go on adding).
  std::string Finish() const;

 private:
  std::string archive_;
};

}  // namespace skywatch::server
