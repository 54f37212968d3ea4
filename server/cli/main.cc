// skywatch: one executable, sub-commands per ../shared/spec/interfaces.md.
#include <exception>
#include <iostream>

#include "engine/core/error.h"
#include "server/cli/commands.h"

int main(int argc, char** argv) {
  using namespace skywatch::cli;
  CLI::App app{
      "Skywatch: panoramic UAV surveillance and recovery with a structure-free fisheye array"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "skywatch 0.1.0");
  Action run;
  AddServeCommand(app, &run);
  AddEdgeCommand(app, &run);
  AddSimulateCommand(app, &run);
  AddTrackCommand(app, &run);
  AddDetectCommand(app, &run);
  AddCalibrateCommand(app, &run);
  AddRecoverCommand(app, &run);
  AddBenchCommand(app, &run);
  AddPlanCommand(app, &run);
  AddExportCommand(app, &run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "skywatch: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }
  try {
    return run ? run() : kExitBadInput;
  } catch (const skywatch::InputError& e) {
    std::cerr << "skywatch: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    // Anything else is a bug, but the user still gets one line, not an abort.
    std::cerr << "skywatch: error: " << e.what() << "\n";
    return 1;
  }
}
