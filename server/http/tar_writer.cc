#include "server/http/tar_writer.h"

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace skywatch::server {
namespace {

constexpr std::size_t kBlock = 512;

// An octal field of `width` bytes: digits, then NUL.
void Octal(char* field, std::size_t width, std::uint64_t value) {
  std::snprintf(field, width, "%0*llo", static_cast<int>(width - 1),
                static_cast<unsigned long long>(value));
}

}  // namespace

void TarWriter::Add(const std::string& name, const std::string& data, std::int64_t mtime) {
  if (name.empty() || name.size() > 100 || name[0] == '/' || name.find("..") != std::string::npos)
    throw std::invalid_argument("tar: bad member name '" + name + "'");
  char header[kBlock];
  std::memset(header, 0, sizeof(header));
  std::memcpy(header, name.data(), name.size());               // name
  Octal(header + 100, 8, 0644);                                // mode
  Octal(header + 108, 8, 0);                                   // uid
  Octal(header + 116, 8, 0);                                   // gid
  Octal(header + 124, 12, data.size());                        // size
  Octal(header + 136, 12, static_cast<std::uint64_t>(mtime));  // mtime
  header[156] = '0';                                           // regular file
  std::memcpy(header + 257, "ustar", 6);                       // magic with NUL
  std::memcpy(header + 263, "00", 2);                          // version
  std::memcpy(header + 265, "skywatch", 8);                    // user name
  std::memcpy(header + 297, "skywatch", 8);                    // group name
  // The checksum: the header's bytes summed with its own field as spaces.
  std::memset(header + 148, ' ', 8);
  unsigned sum = 0;
  for (unsigned char c : header) sum += c;
  std::snprintf(header + 148, 8, "%06o", sum);  // six digits, NUL, the space stays
  archive_.append(header, sizeof(header));
  archive_ += data;
  archive_.append((kBlock - data.size() % kBlock) % kBlock, '\0');
}

std::string TarWriter::Finish() const { return archive_ + std::string(2 * kBlock, '\0'); }

}  // namespace skywatch::server
