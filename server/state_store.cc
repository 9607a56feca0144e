#include "server/state_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "server/content_hash.h"

namespace shellsmooth::server {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[] = "SHSMREC1";  // 8 bytes
constexpr size_t kMagicSize = 8;
constexpr size_t kDigestSize = 64;  // hex SHA-256

void PutLength(uint64_t n, std::string* out) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((n >> (8 * i)) & 0xff));
}

uint64_t GetLength(const std::string& bytes, size_t at) {
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) {
    n |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  }
  return n;
}

std::string ErrnoText() { return std::strerror(errno); }

absl::Status WriteAll(int fd, const std::string& bytes, const fs::path& path) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::UnavailableError(
          absl::StrCat("state dir: cannot write ", path.string(), ": ", ErrnoText()));
    }
    done += static_cast<size_t>(n);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadWhole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrCat("state dir: cannot open ", path.string()));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    return absl::DataLossError(absl::StrCat("state dir: cannot read ", path.string()));
  }
  return std::move(buffer).str();
}

std::string StateName(v1::JobState state) { return absl::StrCat(static_cast<int>(state)); }

std::string PayloadFields(const UploadPayload& p) {
  std::vector<std::string> fields = {absl::StrCat(static_cast<int>(p.kind)),
                                     absl::StrCat(static_cast<int>(p.format)),
                                     p.bytes,
                                     absl::StrCat(p.decoded_bytes),
                                     absl::StrCat(p.size),
                                     absl::StrCat(p.chunks),
                                     p.content_hash,
                                     absl::StrCat(p.inflate_limit),
                                     absl::StrCat(p.documents.size())};
  for (const v1::MeshDocument& doc : p.documents) fields.push_back(doc.SerializeAsString());
  return EncodeRecord(fields);
}

absl::StatusOr<UploadPayload> ParsePayload(const std::string& bytes, const std::string& what) {
  ASSIGN_OR_RETURN(std::vector<std::string> f, DecodeRecord(bytes, what));
  auto bad = [&] { return absl::DataLossError(absl::StrCat(what, ": malformed payload")); };
  if (f.size() < 9) return bad();
  UploadPayload p;
  int kind = 0, format = 0;
  uint64_t documents = 0;
  if (!absl::SimpleAtoi(f[0], &kind) || kind < 0 || kind > 2 || !absl::SimpleAtoi(f[1], &format) ||
      !v1::FileFormat_IsValid(format) || !absl::SimpleAtoi(f[3], &p.decoded_bytes) ||
      !absl::SimpleAtoi(f[4], &p.size) || !absl::SimpleAtoi(f[5], &p.chunks) ||
      !absl::SimpleAtoi(f[7], &p.inflate_limit) || !absl::SimpleAtoi(f[8], &documents) ||
      documents != f.size() - 9) {
    return bad();
  }
  p.kind = static_cast<UploadPayload::Kind>(kind);
  p.format = static_cast<v1::FileFormat>(format);
  p.bytes = std::move(f[2]);
  p.content_hash = std::move(f[6]);
  for (size_t i = 9; i < f.size(); ++i) {
    v1::MeshDocument doc;
    if (!doc.ParseFromString(f[i])) return bad();
    p.documents.push_back(std::move(doc));
  }
  return p;
}

}  // namespace

std::string EncodeRecord(const std::vector<std::string>& fields) {
  std::string out(kMagic, kMagicSize);
  PutLength(fields.size(), &out);
  for (const std::string& field : fields) {
    PutLength(field.size(), &out);
    out += field;
  }
  out += Sha256Hex(out);
  return out;
}

absl::StatusOr<std::vector<std::string>> DecodeRecord(const std::string& bytes,
                                                      const std::string& what) {
  auto bad = [&](const std::string& why) {
    return absl::DataLossError(absl::StrCat(what, ": ", why, "; not used"));
  };
  if (bytes.size() < kMagicSize + 8 + kDigestSize ||
      bytes.compare(0, kMagicSize, kMagic, kMagicSize) != 0) {
    return bad("not a state record (bad magic or truncated)");
  }
  const size_t body = bytes.size() - kDigestSize;
  if (Sha256Hex(std::string_view(bytes).substr(0, body)) != bytes.substr(body)) {
    return bad("checksum mismatch (the file is corrupt)");
  }
  size_t at = kMagicSize;
  const uint64_t count = GetLength(bytes, at);
  at += 8;
  std::vector<std::string> fields;
  for (uint64_t i = 0; i < count; ++i) {
    if (body - at < 8) return bad("truncated field");
    const uint64_t n = GetLength(bytes, at);
    at += 8;
    if (n > body - at) return bad("truncated field");
    fields.push_back(bytes.substr(at, n));
    at += n;
  }
  if (at != body) return bad("trailing bytes");
  return fields;
}

std::string EncodeUpload(const Upload& upload) {
  return EncodeRecord({upload.has_spec ? "1" : "0", upload.spec.SerializeAsString(),
                       PayloadFields(upload.geometry), PayloadFields(upload.mesh)});
}

absl::StatusOr<Upload> DecodeUpload(const std::string& bytes, const std::string& what) {
  ASSIGN_OR_RETURN(std::vector<std::string> f, DecodeRecord(bytes, what));
  if (f.size() != 4 || (f[0] != "0" && f[0] != "1")) {
    return absl::DataLossError(absl::StrCat(what, ": malformed upload record"));
  }
  Upload upload;
  upload.has_spec = f[0] == "1";
  if (!upload.spec.ParseFromString(f[1])) {
    return absl::DataLossError(absl::StrCat(what, ": malformed upload spec"));
  }
  ASSIGN_OR_RETURN(upload.geometry, ParsePayload(f[2], what));
  ASSIGN_OR_RETURN(upload.mesh, ParsePayload(f[3], what));
  return upload;
}

absl::Status WriteFileAtomically(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = fs::path(path).concat(".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    return absl::UnavailableError(
        absl::StrCat("state dir: cannot create ", tmp.string(), ": ", ErrnoText()));
  }
  absl::Status written = WriteAll(fd, bytes, tmp);
  if (written.ok() && ::fsync(fd) != 0) {
    written = absl::UnavailableError(
        absl::StrCat("state dir: cannot fsync ", tmp.string(), ": ", ErrnoText()));
  }
  ::close(fd);
  if (written.ok() && ::rename(tmp.c_str(), path.c_str()) != 0) {
    written = absl::UnavailableError(
        absl::StrCat("state dir: cannot rename to ", path.string(), ": ", ErrnoText()));
  }
  if (!written.ok()) {
    ::unlink(tmp.c_str());
    return written;
  }
  // The rename is durable once the directory is.
  const int dir = ::open(path.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<StateStore>> StateStore::Open(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / "jobs", ec);
  if (ec) {
    return absl::FailedPreconditionError(
        absl::StrCat("--state-dir ", dir.string(), ": cannot create it: ", ec.message()));
  }
  const fs::path probe = dir / "jobs" / ".probe";
  if (absl::Status w = WriteFileAtomically(probe, "probe"); !w.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("--state-dir ", dir.string(), " is not writable: ", w.message()));
  }
  fs::remove(probe, ec);
  return std::unique_ptr<StateStore>(new StateStore(dir));
}

fs::path StateStore::PathOf(const std::string& name, const char* suffix) const {
  std::string id = name.rfind("jobs/", 0) == 0 ? name.substr(5) : name;
  // Job names are ours ([a-z0-9-]); anything else cannot leave the directory.
  std::replace_if(
      id.begin(), id.end(),
      [](char c) { return !(std::isalnum(static_cast<unsigned char>(c)) || c == '-'); }, '_');
  return dir_ / "jobs" / (id + suffix);
}

absl::Status StateStore::SaveJob(const StoredJob& job, const std::string& encoded_upload) {
  RETURN_IF_ERROR(WriteFileAtomically(PathOf(job.name, ".input"), encoded_upload));
  return WriteFileAtomically(
      PathOf(job.name, ".job"),
      EncodeRecord({job.name, job.tenant, job.label, absl::StrFormat("%.6f", job.created_unix_s),
                    absl::StrCat(static_cast<int>(job.result_format))}));
}

absl::Status StateStore::SaveOutcome(const std::string& name, const StoredOutcome& outcome) {
  std::error_code ec;
  if (!fs::exists(PathOf(name, ".job"), ec)) return absl::OkStatus();  // deleted: nothing to keep
  return WriteFileAtomically(
      PathOf(name, ".outcome"),
      EncodeRecord({StateName(outcome.state), absl::StrCat(outcome.error.raw_code()),
                    std::string(outcome.error.message()),
                    absl::StrFormat("%.6f", outcome.finished_unix_s),
                    outcome.report.SerializeAsString(), outcome.result}));
}

absl::StatusOr<Upload> StateStore::LoadUpload(const std::string& name) const {
  const fs::path path = PathOf(name, ".input");
  ASSIGN_OR_RETURN(std::string bytes, ReadWhole(path));
  return DecodeUpload(bytes, absl::StrCat("state dir: ", path.string()));
}

void StateStore::Remove(const std::string& name) {
  std::error_code ec;
  for (const char* suffix : {".job", ".outcome", ".input"}) fs::remove(PathOf(name, suffix), ec);
}

std::vector<LoadedJob> StateStore::LoadAll(std::vector<std::string>* problems) {
  std::vector<LoadedJob> out;
  std::vector<fs::path> orphans;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_ / "jobs", ec)) {
    const fs::path path = entry.path();
    if (path.extension() == ".tmp") {
      fs::remove(path, ec);  // a write that never reached its rename
      continue;
    }
    if (path.extension() != ".job") continue;
    const std::string what = absl::StrCat("state dir: ", path.string());
    absl::StatusOr<std::string> job_bytes = ReadWhole(path);
    absl::StatusOr<std::vector<std::string>> fields =
        job_bytes.ok() ? DecodeRecord(*job_bytes, what)
                       : absl::StatusOr<std::vector<std::string>>(job_bytes.status());
    LoadedJob loaded;
    int format = 0;
    if (fields.ok() && fields->size() == 5 &&
        absl::SimpleAtod((*fields)[3], &loaded.job.created_unix_s) &&
        absl::SimpleAtoi((*fields)[4], &format) && v1::FileFormat_IsValid(format)) {
      loaded.job.result_format = static_cast<v1::FileFormat>(format);
      loaded.job.name = (*fields)[0];
      loaded.job.tenant = (*fields)[1];
      loaded.job.label = (*fields)[2];
    } else {
      problems->push_back(fields.ok() ? absl::StrCat(what, ": malformed job record")
                                      : std::string(fields.status().message()));
      fs::create_directories(dir_ / "jobs" / "corrupt", ec);
      fs::rename(path, dir_ / "jobs" / "corrupt" / path.filename(), ec);
      continue;
    }
    const fs::path outcome_path = PathOf(loaded.job.name, ".outcome");
    if (fs::exists(outcome_path, ec)) {
      const std::string owhat = absl::StrCat("state dir: ", outcome_path.string());
      absl::StatusOr<std::string> bytes = ReadWhole(outcome_path);
      absl::StatusOr<std::vector<std::string>> of =
          bytes.ok() ? DecodeRecord(*bytes, owhat)
                     : absl::StatusOr<std::vector<std::string>>(bytes.status());
      if (!of.ok()) {
        loaded.outcome = of.status();
      } else {
        StoredOutcome o;
        int state = 0, code = 0;
        if (of->size() != 6 || !absl::SimpleAtoi((*of)[0], &state) ||
            !v1::JobState_IsValid(state) || !absl::SimpleAtoi((*of)[1], &code) ||
            !absl::SimpleAtod((*of)[3], &o.finished_unix_s) ||
            !o.report.ParseFromString((*of)[4])) {
          loaded.outcome = absl::DataLossError(absl::StrCat(owhat, ": malformed outcome record"));
        } else {
          o.state = static_cast<v1::JobState>(state);
          o.error = absl::Status(static_cast<absl::StatusCode>(code), (*of)[2]);
          o.result = std::move((*of)[5]);
          loaded.outcome = std::move(o);
        }
      }
    }
    out.push_back(std::move(loaded));
  }
  // An input or outcome without its job file: a crash between the two writes of SaveJob, or
  // an outcome recorded after the job was deleted. Nothing refers to it.
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_ / "jobs", ec)) {
    const fs::path path = entry.path();
    if (path.extension() != ".input" && path.extension() != ".outcome") continue;
    if (!fs::exists(fs::path(path).replace_extension(".job"), ec)) orphans.push_back(path);
  }
  for (const fs::path& path : orphans) fs::remove(path, ec);
  std::sort(out.begin(), out.end(), [](const LoadedJob& a, const LoadedJob& b) {
    return a.job.created_unix_s != b.job.created_unix_s
               ? a.job.created_unix_s < b.job.created_unix_s
               : a.job.name < b.job.name;
  });
  return out;
}

int64_t StateStore::DiskBytes() const {
  int64_t total = 0;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_ / "jobs", ec)) {
    if (entry.is_regular_file(ec)) total += static_cast<int64_t>(entry.file_size(ec));
  }
  return total;
}

}  // namespace shellsmooth::server
