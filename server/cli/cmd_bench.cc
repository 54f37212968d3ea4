#include "server/cli/commands.h"

namespace skywatch::cli {

void AddBenchCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "bench", "Measure the pipeline on synthetic frames (prints one JSON object)");
  struct Opts {
    int cameras = 4, size = 1024, frames = 300;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--cameras", o->cameras, "Number of cameras")->capture_default_str();
  cmd->add_option("--size", o->size, "Frame width and height in pixels")->capture_default_str();
  cmd->add_option("--frames", o->frames, "Frame sets to process")->capture_default_str();
  cmd->callback(
      [run] { *run = [] { return NotImplemented("bench", "the pipeline is issue 8"); }; });
}

}  // namespace skywatch::cli
