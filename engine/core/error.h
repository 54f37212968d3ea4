#pragma once
// The error policy (docs/conventions.md): bad input raises InputError with a
// message that names the file, the line or JSON path, and the problem. The
// command line turns it into one line on stderr and exit status 2.
#include <stdexcept>
#include <string>

namespace skywatch {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// "file:line: what" (line omitted when 0).
inline std::string Where(const std::string& file, long line = 0) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

}  // namespace skywatch
