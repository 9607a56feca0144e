// `shellsmooth` sub-commands of the remote job API (docs/cli.md "Job commands"): submit, watch,
// fetch, cancel, jobs and health. Every command takes --server HOST:PORT and the connection flags
// (--token, --token-file, --ca-cert, --client-cert, --client-key, --deadline). Exit codes as
// client/cli_common.h: 0 ok, 3 bad input, 5 server unreachable (health: also not serving).
#pragma once

#include "CLI/CLI.hpp"

namespace shellsmooth::remote {

// Adds the sub-commands to `app`; the chosen command's exit code is stored in *exit_code.
void AddRemoteCommands(CLI::App& app, int* exit_code);

}  // namespace shellsmooth::remote
