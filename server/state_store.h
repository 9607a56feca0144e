// The server's state directory (--state-dir, docs/api.md "State directory"): what a restart, a
// crash or a scale-down must not lose. Per accepted job (SubmitJob) three files in D/jobs, named
// after the job's id (the part after "jobs/"):
//   <id>.job      name, tenant, label, creation time (UNIX seconds), result format — written
//                 at acceptance;
//   <id>.input    the upload as received (spec, geometry and mesh payloads) — written before
//                 <id>.job, so a job file always has its input behind it;
//   <id>.outcome  the final state, error, report and result bytes — written when the job ends.
// Every file is a record (magic, length-prefixed fields, the hex SHA-256 of all that) written
// atomically: a temporary file in the same directory, fsync, rename, fsync of the directory.
// A record whose checksum or framing does not match is never used: reading it is DATA_LOSS
// naming the file. Thread-safe (each call touches only its job's files).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/upload.h"
#include "shellsmooth/v1/service.pb.h"

namespace shellsmooth::server {

// Length-prefixed fields with a trailing checksum (the on-disk record format).
std::string EncodeRecord(const std::vector<std::string>& fields);
// The fields of `bytes`; DATA_LOSS naming `what` for a bad magic, framing or checksum.
absl::StatusOr<std::vector<std::string>> DecodeRecord(const std::string& bytes,
                                                      const std::string& what);

// An upload as one record (spec, both payloads with their kind, format, bytes or documents and
// content hash); DecodeUpload is its inverse (DATA_LOSS naming `what` when it does not parse).
std::string EncodeUpload(const Upload& upload);
absl::StatusOr<Upload> DecodeUpload(const std::string& bytes, const std::string& what);

struct StoredJob {
  std::string name;  // "jobs/<instance>-<id>"
  std::string tenant;
  std::string label;
  double created_unix_s = 0;
  v1::FileFormat result_format = v1::FILE_FORMAT_MSH;
};

struct StoredOutcome {
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;  // SUCCEEDED, FAILED or CANCELLED
  absl::Status error;                              // FAILED / CANCELLED
  double finished_unix_s = 0;
  v1::SmoothingReport report;  // SUCCEEDED
  std::string result;          // SUCCEEDED: the result mesh file bytes
};

// What LoadAll found for one job file.
struct LoadedJob {
  StoredJob job;
  // The outcome when the job had finished (its error when the file is corrupt); nullopt when
  // the job was queued or running.
  std::optional<absl::StatusOr<StoredOutcome>> outcome;
};

class StateStore {
 public:
  // Creates D and D/jobs when missing; FAILED_PRECONDITION naming D when it cannot be created
  // or written.
  static absl::StatusOr<std::unique_ptr<StateStore>> Open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }

  // At acceptance: the upload, then the job file. Errors (disk full, ...) name the file.
  absl::Status SaveJob(const StoredJob& job, const std::string& encoded_upload);
  // When a job ends. Nothing is written for a job whose files were removed (deleted while it
  // ran or waited), so a deleted job leaves no outcome behind.
  absl::Status SaveOutcome(const std::string& name, const StoredOutcome& outcome);
  // The stored upload of job `name` (DATA_LOSS / NOT_FOUND naming the file).
  absl::StatusOr<Upload> LoadUpload(const std::string& name) const;
  // Deletes the job's files (deleted or expired jobs); missing files are not an error.
  void Remove(const std::string& name);

  // Every job file in creation order. `problems` receives one message per job file that could
  // not be read (those jobs cannot be attributed to a tenant and are moved aside to
  // D/jobs/corrupt/); leftover temporary files and inputs or outcomes without their job file
  // are deleted. Only before any job is accepted.
  std::vector<LoadedJob> LoadAll(std::vector<std::string>* problems);

  // Bytes of all the job files (for the operator's metrics).
  int64_t DiskBytes() const;

 private:
  explicit StateStore(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::filesystem::path PathOf(const std::string& name, const char* suffix) const;

  const std::filesystem::path dir_;
};

// Writes `bytes` to `path` atomically (temporary file, fsync, rename, fsync of the directory).
absl::Status WriteFileAtomically(const std::filesystem::path& path, const std::string& bytes);

}  // namespace shellsmooth::server
