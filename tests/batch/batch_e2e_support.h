// End-to-end support for the `shellsmooth batch --server` tests: starts the real
// `shellsmooth-server` binary on 127.0.0.1 (free port), runs the real `shellsmooth` CLI in a
// subprocess, and compares smoothed meshes node by node.
// Binaries: SHELLSMOOTH_BINARY_DIR/bin/{shellsmooth,shellsmooth-server} (compile definition of
// shellsmooth_test_support, like tests/client/cli_runner.h).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/common/test_files.h"

#include "core/mesh/shell_mesh.h"
#include "tests/common/test_files.h"

extern char** environ;

namespace shellsmooth::testing {

inline std::filesystem::path BuiltBinary(const std::string& name) {
  return std::filesystem::path(SHELLSMOOTH_BINARY_DIR) / "bin" / name;
}

// The real server as a child process. Start() launches `shellsmooth-server --listen
// 127.0.0.1:0 [extra args]` (set_listen: another address) with stdout/stderr in files under
// `scratch` and waits (up to `timeout`) for its "listening on HOST:PORT" line. Stop() (also the
// destructor) sends SIGTERM and reaps it (SIGKILL after 30 s).
class ServerProcess {
 public:
  ServerProcess() = default;
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;
  ~ServerProcess() { Stop(); }

  // Returns an empty string on success, else what went wrong (with the server's stderr).
  std::string Start(const std::filesystem::path& scratch,
                    const std::vector<std::string>& extra_args = {},
                    std::chrono::seconds timeout = std::chrono::seconds(60)) {
    out_path_ = scratch / "server.stdout";
    err_path_ = scratch / "server.stderr";
    const std::string binary = BuiltBinary("shellsmooth-server").string();
    std::vector<std::string> args = {binary, "--listen", listen_};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      pid_ = -1;
      return "cannot start " + binary + ": " + std::strerror(rc);
    }
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string out = testing::ReadFileContent(out_path_);
      const auto at = out.find("listening on ");
      if (at != std::string::npos && out.find('\n', at) != std::string::npos) {
        address_ = out.substr(at + 13, out.find('\n', at) - at - 13);
        return "";
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return "shellsmooth-server exited before listening: " + testing::ReadFileContent(err_path_);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return "shellsmooth-server printed no 'listening on' line within the timeout: " +
           testing::ReadFileContent(err_path_);
  }

  // The --listen address of the next Start (default 127.0.0.1:0, a free port).
  void set_listen(const std::string& listen) { listen_ = listen; }
  // HOST:PORT from the server's "listening on" line.
  const std::string& address() const { return address_; }
  std::string stderr_text() const { return testing::ReadFileContent(err_path_); }

  // Exit status of the server (-1 when it was not running or had to be killed).
  int Stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        pid_ = -1;
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  std::string listen_ = "127.0.0.1:0";
  std::string address_;
  std::filesystem::path out_path_, err_path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs the built `shellsmooth` CLI with `args` (appended verbatim; quote paths yourself),
// stdout/stderr captured in scratch/<tag>.stdout|.stderr.
inline CommandResult RunShellsmooth(const std::string& args, const std::filesystem::path& scratch,
                                    const std::string& tag) {
  const auto out = scratch / (tag + ".stdout"), err = scratch / (tag + ".stderr");
  const std::string cmd = BuiltBinary("shellsmooth").string() + " " + args + " >" +
                          out.string() + " 2>" + err.string();
  const int raw = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = testing::ReadFileContent(out);
  r.err = testing::ReadFileContent(err);
  return r;
}

// Largest node distance between two meshes of the same node count, divided by the diagonal of
// a's bounding box (model units cancel). nullopt when the node counts differ.
inline std::optional<double> MaxRelativeNodeDifference(const ShellMesh& a, const ShellMesh& b) {
  if (a.NumNodes() != b.NumNodes() || a.NumNodes() == 0) return std::nullopt;
  Vec3 lo = a.xyz[0], hi = a.xyz[0];
  double max_d = 0.0;
  for (int32_t i = 0; i < a.NumNodes(); ++i) {
    lo = lo.cwiseMin(a.xyz[static_cast<size_t>(i)]);
    hi = hi.cwiseMax(a.xyz[static_cast<size_t>(i)]);
    max_d = std::max(max_d, (a.xyz[static_cast<size_t>(i)] - b.xyz[static_cast<size_t>(i)]).norm());
  }
  const double diagonal = (hi - lo).norm();
  return diagonal > 0.0 ? max_d / diagonal : max_d;
}

// Rows of a summary CSV (header dropped), each split into its fields (a field in double quotes
// may hold commas; "" inside it is one quote).
inline std::vector<std::vector<std::string>> ReadSummaryRows(const std::filesystem::path& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(testing::ReadFileContent(csv));
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          fields.back() += '"';
          ++i;
        } else if (c == '"') {
          quoted = false;
        } else {
          fields.back() += c;
        }
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    rows.push_back(std::move(fields));
  }
  return rows;
}

}  // namespace shellsmooth::testing
