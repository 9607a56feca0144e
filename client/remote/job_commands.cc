#include "client/remote/job_commands.h"

#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/cli_common.h"
#include "client/remote/remote_client.h"
#include "proto/convert/json.h"

namespace shellsmooth::remote {
namespace {

struct ConnectionFlags {
  RemoteOptions options;
  std::string token_file;
};

void AddConnectionFlags(CLI::App* cmd, ConnectionFlags* flags) {
  cmd->add_option("--server", flags->options.server, "Server address HOST:PORT")->required();
  cmd->add_option("--token", flags->options.token, "Bearer token");
  cmd->add_option("--token-file", flags->token_file, "File holding the bearer token");
  cmd->add_option("--ca-cert", flags->options.ca_cert, "PEM CA that signed the server (TLS)");
  cmd->add_option("--client-cert", flags->options.client_cert, "PEM client certificate (mTLS)");
  cmd->add_option("--client-key", flags->options.client_key, "PEM client key (mTLS)");
  cmd->add_option("--deadline", flags->options.deadline_s, "Per-call deadline, seconds");
}

// Resolves --token-file into the options.
absl::StatusOr<RemoteOptions> Resolve(const ConnectionFlags& flags) {
  RemoteOptions options = flags.options;
  if (!flags.token_file.empty()) {
    std::ifstream in(flags.token_file, std::ios::binary);
    if (!in) return absl::NotFoundError(absl::StrCat(flags.token_file, ": cannot read"));
    std::ostringstream content;
    content << in.rdbuf();
    options.token = std::string(absl::StripAsciiWhitespace(content.str()));
  }
  return options;
}

absl::StatusOr<v1::FileFormat> ParseFormat(const std::string& name) {
  if (name.empty()) return v1::FILE_FORMAT_UNSPECIFIED;
  if (name == "msh") return v1::FILE_FORMAT_MSH;
  if (name == "nastran" || name == "bdf") return v1::FILE_FORMAT_NASTRAN;
  if (name == "vtu") return v1::FILE_FORMAT_VTU;
  if (name == "lsdyna" || name == "k") return v1::FILE_FORMAT_LSDYNA;
  if (name == "abaqus" || name == "inp") return v1::FILE_FORMAT_ABAQUS;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown result format '", name, "' (msh, nastran, vtu, lsdyna, abaqus)"));
}

void PrintProgress(const v1::Progress& p) {
  std::cout << absl::StrFormat(
                   "%-6s iter %3d  curves %5d  faces %5d  failing %6d  move %.3g  "
                   "min_dist %.3f  mean_dist %.3f  %.2fs",
                   p.stage(), p.iteration(), p.active_curves(), p.active_faces(), p.failing(),
                   p.max_move_rel(), p.min_distortion(), p.mean_distortion(), p.elapsed_s())
            << std::endl;
}

int PrintJson(const google::protobuf::Message& message) {
  absl::StatusOr<std::string> json = ToJson(message, /*pretty=*/false);
  if (!json.ok()) return cli::ReportError(json.status());
  std::cout << *json << "\n";
  return cli::kExitOk;
}

absl::Status WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) return absl::PermissionDeniedError(absl::StrCat(path, ": cannot write"));
  return absl::OkStatus();
}

struct SubmitFlags {
  ConnectionFlags connection;
  std::string geometry, mesh, label, format, options_json;
};

struct NameFlags {
  ConnectionFlags connection;
  std::string name, output, report;
};

}  // namespace

void AddRemoteCommands(CLI::App& app, int* exit_code) {
  {
    auto flags = std::make_shared<SubmitFlags>();
    CLI::App* cmd = app.add_subcommand("submit", "Submit a smoothing job to a server; prints it");
    AddConnectionFlags(cmd, &flags->connection);
    cmd->add_option("--geometry", flags->geometry, "Faceted B-rep (.msh)")->required();
    cmd->add_option("--mesh", flags->mesh, "Shell mesh (.msh, .bdf/.nas)")->required();
    cmd->add_option("--label", flags->label, "Free text shown by `jobs`");
    cmd->add_option("--format", flags->format,
                    "Result format: msh, nastran, vtu, lsdyna, abaqus (a deck upload's own "
                    "format: the whole deck; unset: the mesh's format)");
    cmd->add_option("--options-json", flags->options_json,
                    "Smoothing options as shellsmooth.v1.SmoothOptions JSON");
    cmd->callback([flags, exit_code] {
      auto options = Resolve(flags->connection);
      if (!options.ok()) return void(*exit_code = cli::ReportError(options.status()));
      auto format = ParseFormat(flags->format);
      if (!format.ok()) return void(*exit_code = cli::ReportError(format.status()));
      v1::SmoothOptions smooth;
      if (!flags->options_json.empty()) {
        if (absl::Status s = FromJson(flags->options_json, &smooth); !s.ok()) {
          return void(*exit_code = cli::ReportError(s));
        }
      }
      auto job = SubmitRemote(*options, flags->geometry, flags->mesh, smooth, *format,
                              flags->label);
      if (!job.ok()) return void(*exit_code = cli::ReportError(job.status()));
      *exit_code = PrintJson(*job);
    });
  }
  {
    auto flags = std::make_shared<NameFlags>();
    CLI::App* cmd = app.add_subcommand("watch", "Stream a job's progress until it finishes");
    AddConnectionFlags(cmd, &flags->connection);
    cmd->add_option("JOB", flags->name, "Job name (jobs/...)")->required();
    cmd->callback([flags, exit_code] {
      auto options = Resolve(flags->connection);
      if (!options.ok()) return void(*exit_code = cli::ReportError(options.status()));
      auto report = WatchRemote(*options, flags->name, PrintProgress);
      if (!report.ok()) return void(*exit_code = cli::ReportError(report.status()));
      std::cout << "done: " << report->stop_reason() << "\n";
      *exit_code = cli::kExitOk;
    });
  }
  {
    auto flags = std::make_shared<NameFlags>();
    CLI::App* cmd = app.add_subcommand("fetch", "Download a finished job's result mesh");
    AddConnectionFlags(cmd, &flags->connection);
    cmd->add_option("JOB", flags->name, "Job name (jobs/...)")->required();
    cmd->add_option("-o,--output", flags->output, "Result mesh file")->required();
    cmd->add_option("--report", flags->report, "Write the smoothing report JSON here");
    cmd->callback([flags, exit_code] {
      auto options = Resolve(flags->connection);
      if (!options.ok()) return void(*exit_code = cli::ReportError(options.status()));
      auto outcome = FetchRemote(*options, flags->name);
      if (!outcome.ok()) return void(*exit_code = cli::ReportError(outcome.status()));
      if (absl::Status s = WriteBytes(flags->output, outcome->result); !s.ok()) {
        return void(*exit_code = cli::ReportError(s));
      }
      if (!flags->report.empty()) {
        auto json = ToJson(outcome->report, /*pretty=*/true);
        if (!json.ok()) return void(*exit_code = cli::ReportError(json.status()));
        if (absl::Status s = WriteBytes(flags->report, *json + "\n"); !s.ok()) {
          return void(*exit_code = cli::ReportError(s));
        }
      }
      *exit_code = cli::kExitOk;
    });
  }
  {
    auto flags = std::make_shared<NameFlags>();
    CLI::App* cmd = app.add_subcommand("cancel", "Cancel a job; prints it");
    AddConnectionFlags(cmd, &flags->connection);
    cmd->add_option("JOB", flags->name, "Job name (jobs/...)")->required();
    cmd->callback([flags, exit_code] {
      auto options = Resolve(flags->connection);
      if (!options.ok()) return void(*exit_code = cli::ReportError(options.status()));
      auto job = CancelRemote(*options, flags->name);
      if (!job.ok()) return void(*exit_code = cli::ReportError(job.status()));
      *exit_code = PrintJson(*job);
    });
  }
  {
    auto flags = std::make_shared<NameFlags>();
    CLI::App* cmd = app.add_subcommand("jobs", "List the server's jobs, one JSON object a line");
    AddConnectionFlags(cmd, &flags->connection);
    cmd->callback([flags, exit_code] {
      auto options = Resolve(flags->connection);
      if (!options.ok()) return void(*exit_code = cli::ReportError(options.status()));
      auto jobs = ListRemote(*options);
      if (!jobs.ok()) return void(*exit_code = cli::ReportError(jobs.status()));
      *exit_code = cli::kExitOk;
      for (const v1::Job& job : *jobs) {
        if (int code = PrintJson(job); code != cli::kExitOk) *exit_code = code;
      }
    });
  }
  {
    auto flags = std::make_shared<NameFlags>();
    CLI::App* cmd = app.add_subcommand(
        "health", "grpc.health.v1 check: exit 0 when SERVING, 5 when unreachable or not serving");
    AddConnectionFlags(cmd, &flags->connection);
    cmd->callback([flags, exit_code] {
      auto options = Resolve(flags->connection);
      if (!options.ok()) return void(*exit_code = cli::ReportError(options.status()));
      auto serving = HealthRemote(*options);
      if (!serving.ok()) {
        cli::ReportError(serving.status());
        return void(*exit_code = cli::kExitUnreachable);
      }
      std::cout << (*serving ? "SERVING" : "NOT_SERVING") << "\n";
      *exit_code = *serving ? cli::kExitOk : cli::kExitUnreachable;
    });
  }
}

}  // namespace shellsmooth::remote
