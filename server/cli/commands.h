#pragma once
// One registration function per sub-command (cmd_<name>.cc).
#include "server/cli/cli_common.h"

namespace skywatch::cli {

void AddServeCommand(CLI::App& app, Action* run);
void AddEdgeCommand(CLI::App& app, Action* run);
void AddSimulateCommand(CLI::App& app, Action* run);
void AddTrackCommand(CLI::App& app, Action* run);
void AddDetectCommand(CLI::App& app, Action* run);
void AddCalibrateCommand(CLI::App& app, Action* run);
void AddRecoverCommand(CLI::App& app, Action* run);
void AddBenchCommand(CLI::App& app, Action* run);
void AddPlanCommand(CLI::App& app, Action* run);
void AddExportCommand(CLI::App& app, Action* run);

}  // namespace skywatch::cli
