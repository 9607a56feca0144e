// `shellsmooth inspect --geometry GEOM --mesh MESH [--json]` (docs/cli.md, docs/report.md):
// initialises the geometry (parametrisation + indexes), locates every mesh node on it and reports.
#pragma once

#include "CLI/CLI.hpp"

namespace shellsmooth::cli {

void AddInspectCommand(CLI::App& app, int* exit_code);

}  // namespace shellsmooth::cli
