// Runs the real `shellsmooth` binary in a subprocess and captures exit code, stdout, stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include "tests/common/test_files.h"

namespace shellsmooth::testing {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::filesystem::path CliBinary() {
  return std::filesystem::path(SHELLSMOOTH_BINARY_DIR) / "bin" / "shellsmooth";
}

// `args` is appended to the binary path verbatim (quote paths yourself).
inline CliResult RunCli(const std::string& args, const std::filesystem::path& scratch) {
  const auto out = scratch / "cli.stdout", err = scratch / "cli.stderr";
  const std::string cmd = CliBinary().string() + " " + args + " >" + out.string() + " 2>" +
                          err.string();
  const int raw = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = testing::ReadFileContent(out);
  r.err = testing::ReadFileContent(err);
  return r;
}

}  // namespace shellsmooth::testing
