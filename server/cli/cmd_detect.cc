#include "server/cli/commands.h"

namespace skywatch::cli {

void AddDetectCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "detect", "Detection only: background model, morphology, region merging, candidates");
  struct Opts {
    std::vector<std::string> videos, masks;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--video", o->videos, "ID=FILE, one per camera")->required();
  cmd->add_option("--mask", o->masks, "ID=FILE, 8-bit mask (0 = ignore)");
  cmd->add_option("--out", o->out, "detections.csv to write")->required();
  cmd->callback([run, o] {
    *run = [o] {
      ParseIdPairs(o->videos, "--video");
      ParseIdPairs(o->masks, "--mask");
      return NotImplemented("detect", "detection is issue 4");
    };
  });
}

}  // namespace skywatch::cli
