#pragma once
// One log line, one write. serve's threads (cameras, the hub, the store, the
// outputs, the main thread) all log to stderr; a line written in `<<` pieces
// can be split by another thread's line, which a reader (a person, journald,
// a test waiting for a line) then sees as two broken lines. LogLine composes
// the whole line first and hands it to the stream in one insertion, under a
// process-wide lock (so it also holds when std::cerr is redirected to a
// buffer that is not thread-safe).

#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <string_view>

namespace skywatch {

// Writes `line` and a newline to `out` in one insertion.
inline void WriteLogLine(std::string_view line, std::ostream& out = std::cerr) {
  static std::mutex mutex;
  std::string text;
  text.reserve(line.size() + 1);
  text.append(line);
  text.push_back('\n');
  const std::lock_guard<std::mutex> lock(mutex);
  out << text;
  out.flush();
}

// LogLine("skywatch serve: camera ", id, " lost") writes the parts as
// `operator<<` would, as one line on stderr.
template <class... Parts>
void LogLine(const Parts&... parts) {
  std::ostringstream line;
  (line << ... << parts);
  WriteLogLine(line.str());
}

}  // namespace skywatch
