// `shellsmooth convert IN OUT [--geometry GEOM]` — formats follow the extensions.
#pragma once

#include "CLI/CLI.hpp"

namespace shellsmooth::cli {

void AddConvertCommand(CLI::App& app, int* exit_code);

}  // namespace shellsmooth::cli
