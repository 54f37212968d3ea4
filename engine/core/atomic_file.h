#pragma once
// Outputs are never left half-written: data goes to "<path>.tmp-<pid>" and is
// renamed over <path> only when the writer finished without an exception.
#include <functional>
#include <iosfwd>
#include <string>

namespace skywatch {

// Calls `write` with a stream on a temporary file next to `path`, then
// flushes, fsyncs and renames it to `path`. Throws InputError when the file
// cannot be created or written; the temporary file is removed on any failure.
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Reads a whole file; throws InputError naming the file when it cannot.
std::string ReadWholeFile(const std::string& path);

}  // namespace skywatch
