// `shellsmooth quality MESH [--geometry GEOM] [--json] [--threshold NAME=VALUE]... [--bins N]`
#pragma once

#include <string>
#include <vector>

#include "CLI/CLI.hpp"

namespace shellsmooth::cli {

struct QualityCommandOptions {
  std::string mesh_path;
  std::string geometry_path;  // empty: no geometry (no `inverted`, default reference normals)
  bool json = false;
  std::vector<std::string> thresholds;  // NAME=VALUE
  int bins = 10;
};

// Registers the sub-command; `run` receives the exit code of the command.
void AddQualityCommand(CLI::App& app, int* exit_code);

// Runs the command; returns the process exit code.
int RunQuality(const QualityCommandOptions& options);

}  // namespace shellsmooth::cli
