// Client library of the shellsmooth gRPC service (docs/api.md; the CLI's remote mode): channel
// set-up (plaintext, TLS, mutual TLS, bearer token), file uploads streamed as raw file bytes in
// chunks of kUploadChunkBytes (≤ 4 MiB per message), and one function per RPC family. gRPC statuses
// come back as absl::Status with the same canonical code and the server's message.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "grpcpp/channel.h"
#include "shellsmooth/v1/service.grpc.pb.h"

namespace shellsmooth::remote {

struct RemoteOptions {
  std::string server;  // host:port
  std::string token;   // bearer token ("" = none)
  // PEM files: CA to verify the server (enables TLS), client certificate + key (mutual TLS).
  std::string ca_cert, client_cert, client_key;
  double deadline_s = 0;  // per call, seconds (0 = none)
};

struct RemoteSmoothOutcome {
  v1::SmoothingReport report;
  std::string result;  // result mesh file bytes
  v1::FileFormat result_format = v1::FILE_FORMAT_UNSPECIFIED;
  std::string job_name;  // the job the server ran
};

// Raw upload chunk size (1 MiB: the message stays far below the 4 MiB default limit).
inline constexpr size_t kUploadChunkBytes = size_t{1} << 20;

using ProgressCallback = std::function<void(const v1::Progress&)>;

// The client's one place where gRPC statuses become absl statuses: the same code and message,
// and the server's error details (service.proto RpcStatus: RetryInfo, ErrorInfo) as payloads
// under their type URLs ("type.googleapis.com/google.rpc.RetryInfo", ...), which
// cli::ExitCodeFor reads.
absl::Status FromGrpc(const grpc::Status& status);

// A channel for `options` (TLS when any certificate is given). INVALID_ARGUMENT when the
// server is empty, NOT_FOUND for an unreadable PEM file.
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const RemoteOptions& options);

// The file format of a mesh / geometry path by extension: .msh, .vtu, an analysis deck
// (Nastran .bdf/.nas/.dat/.fem/.blk/.bulk, LS-DYNA .k/.key/.dyn, Abaqus .inp) or a CAD model
// (.step/.stp, .iges/.igs, .brep/.brp: geometry uploads only); each also .gz.
absl::StatusOr<v1::FileFormat> FileFormatFromPath(const std::filesystem::path& path);

// One call does it all (Smooth): streams the spec, the geometry and mesh files, calls
// `on_progress` (may be empty) for every progress event, returns the report and result bytes.
// `result_format` UNSPECIFIED = the mesh's format.
absl::StatusOr<RemoteSmoothOutcome> SmoothRemote(const RemoteOptions& options,
                                                 const std::filesystem::path& geometry,
                                                 const std::filesystem::path& mesh,
                                                 const v1::SmoothOptions& smooth_options,
                                                 v1::FileFormat result_format,
                                                 const ProgressCallback& on_progress);
// Same on an existing channel (tests: in-process channels). `geometry_hash` non-empty names a
// geometry uploaded before instead of sending `geometry` (which may then be empty).
absl::StatusOr<RemoteSmoothOutcome> SmoothOnChannel(
    const std::shared_ptr<grpc::ChannelInterface>& channel, const RemoteOptions& options,
    const std::filesystem::path& geometry, const std::string& geometry_hash,
    const std::filesystem::path& mesh, const v1::SmoothOptions& smooth_options,
    v1::FileFormat result_format, const ProgressCallback& on_progress);

// Job API.
absl::StatusOr<v1::Job> SubmitRemote(const RemoteOptions& options,
                                     const std::filesystem::path& geometry,
                                     const std::filesystem::path& mesh,
                                     const v1::SmoothOptions& smooth_options,
                                     v1::FileFormat result_format, const std::string& label);
// Streams the progress of job `name` (history first) to `on_progress`; returns the final
// report (the job's error status when it failed or was cancelled).
absl::StatusOr<v1::SmoothingReport> WatchRemote(const RemoteOptions& options,
                                                const std::string& name,
                                                const ProgressCallback& on_progress);
absl::StatusOr<RemoteSmoothOutcome> FetchRemote(const RemoteOptions& options,
                                                const std::string& name);
absl::StatusOr<v1::Job> CancelRemote(const RemoteOptions& options, const std::string& name);
absl::StatusOr<v1::Job> GetJobRemote(const RemoteOptions& options, const std::string& name);
// Every job (all pages).
absl::StatusOr<std::vector<v1::Job>> ListRemote(const RemoteOptions& options);
absl::StatusOr<v1::UploadGeometryResponse> UploadGeometryRemote(
    const RemoteOptions& options, const std::filesystem::path& geometry);

// grpc.health.v1 Check of the whole server: true = SERVING, false = NOT_SERVING / unknown;
// UNAVAILABLE / DEADLINE_EXCEEDED when unreachable (default deadline 5 s when none is set).
absl::StatusOr<bool> HealthRemote(const RemoteOptions& options);

}  // namespace shellsmooth::remote
