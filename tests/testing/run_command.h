#pragma once
// Runs the built `skywatch` executable from tests and captures its output.
#include <string>
#include <vector>

namespace skywatch::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `skywatch` with the arguments (no shell quoting issues: each argument
// is passed as is).
CommandResult RunSkywatch(const std::vector<std::string>& args);

// In a forked child: replaces the process with `skywatch args...` (the
// build's binary); exits 127 if exec fails. Never returns.
[[noreturn]] void ExecSkywatch(const std::vector<std::string>& args);

// A fresh empty folder under the system temp dir, removed by the caller.
std::string MakeTempDir(const std::string& prefix);

}  // namespace skywatch::testing
