// libFuzzer target: the server's upload path (server/upload.h) on arbitrary upload streams —
// UploadAssembler::Add for every part, Finish, then DecodeGeometry and DecodeMesh under a small
// memory budget, as SubmitJob / Smooth / EvaluateQuality run them.
//
// Input: byte 0 = flags (bit 0: the spec must come first; bits 1–2: the upload limit, 4 KiB ·
// 64 KiB · 1 MiB · 16 MiB), then parts, each a 3-byte little-endian length and that many bytes of
// a serialized v1::UploadPart (upload_fuzz_seeds writes real uploads in this form).
// Every call must return a status — never crash, overflow, hang or read out of bounds — and:
// nothing accepted exceeds the limit; raw file bytes hash as themselves (SHA-256 of the bytes);
// the memory budget is back to zero once the upload and the decodes are gone.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "server/content_hash.h"
#include "server/memory_budget.h"
#include "server/upload.h"
#include "shellsmooth/v1/service.pb.h"

namespace {

using shellsmooth::server::MemoryBudget;
using shellsmooth::server::MemoryLimits;
using shellsmooth::server::MemoryUse;
using shellsmooth::server::UploadPayload;

void CheckPayload(const UploadPayload& payload) {
  if (payload.kind == UploadPayload::Kind::kFileBytes &&
      payload.content_hash != shellsmooth::server::Sha256Hex(payload.bytes)) {
    std::abort();  // raw bytes must hash as the file they are
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool require_spec = (data[0] & 1) != 0;
  static constexpr int64_t kLimits[] = {int64_t{4} << 10, int64_t{64} << 10, int64_t{1} << 20,
                                        int64_t{16} << 20};
  const int64_t max_bytes = kLimits[(data[0] >> 1) & 3];
  MemoryLimits limits;
  limits.total = int64_t{256} << 20;
  MemoryBudget budget(limits);
  {
    MemoryBudget::Reservation upload_memory = budget.Empty(MemoryUse::kUpload, "");
    shellsmooth::server::UploadAssembler assembler(max_bytes, &upload_memory);
    size_t at = 1;
    bool ok = true;
    while (ok && at + 3 <= size) {
      const size_t length = data[at] | (size_t{data[at + 1]} << 8) | (size_t{data[at + 2]} << 16);
      at += 3;
      if (length > size - at) break;
      shellsmooth::v1::UploadPart part;
      if (!part.ParseFromArray(data + at, static_cast<int>(length))) break;
      at += length;
      ok = assembler.Add(&part, require_spec).ok();
      if (assembler.total_bytes() > max_bytes) std::abort();  // accepted past the limit
    }
    if (!ok) return 0;  // the server ends the call at the first error
    shellsmooth::server::Upload upload = assembler.Finish();
    CheckPayload(upload.geometry);
    CheckPayload(upload.mesh);
    if (upload.geometry.kind != UploadPayload::Kind::kNone) {
      MemoryBudget::Reservation decode = budget.Empty(MemoryUse::kDecode, "");
      (void)shellsmooth::server::DecodeGeometry(upload.geometry, &decode);
    }
    if (upload.mesh.kind != UploadPayload::Kind::kNone) {
      MemoryBudget::Reservation decode = budget.Empty(MemoryUse::kDecode, "");
      (void)shellsmooth::server::DecodeMesh(upload.mesh, &decode);
    }
  }
  if (budget.used() != 0) std::abort();  // every reservation released
  return 0;
}
