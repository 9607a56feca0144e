// shellsmooth — command-line front end (docs/cli.md). Runs the core in-process by default.
#include <iostream>

#include "CLI/CLI.hpp"
#include "client/cli_common.h"
#include "client/batch_command.h"
#include "client/convert_command.h"
#include "client/inspect_command.h"
#include "client/smooth_command.h"
#include "client/quality_command.h"
#include "client/remote/job_commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "shellsmooth — smoothing of shell meshes on faceted B-rep geometry.\n"
      "Exit codes: 0 ok, 2 bad usage, 3 bad input, 4 guarantee not met, 5 server unreachable, "
      "6 too large for the server, 75 server busy (retry)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "shellsmooth 0.1.0");
  int exit_code = shellsmooth::cli::kExitOk;
  shellsmooth::cli::AddQualityCommand(app, &exit_code);
  shellsmooth::cli::AddConvertCommand(app, &exit_code);
  shellsmooth::cli::AddInspectCommand(app, &exit_code);
  shellsmooth::cli::AddSmoothCommand(app, &exit_code);
  shellsmooth::cli::AddBatchCommand(app, &exit_code);
  shellsmooth::remote::AddRemoteCommands(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : shellsmooth::cli::kExitUsage;
  }
  return exit_code;
}
