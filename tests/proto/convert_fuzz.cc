// libFuzzer target: the wire-to-model conversions of proto/convert/smoothing_convert.h on
// arbitrary messages. The first byte picks the message (even: v1::MeshDocument, odd:
// v1::SmoothOptions), the rest is its serialized form. FromProto must return a status — never
// crash, overflow, hang or read out of bounds — and a document it accepts converts back to a
// message with the same block sizes; accepted options convert back to options it accepts again.
// Seeds (tests/proto/fuzz_seeds): the bundled smoke case's geometry and mesh and default and
// full options, as uploads carry them.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "proto/convert/smoothing_convert.h"
#include "shellsmooth/v1/mesh.pb.h"
#include "shellsmooth/v1/smoothing.pb.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool options = (data[0] & 1) != 0;
  const void* body = data + 1;
  const int body_size = static_cast<int>(std::min<size_t>(size - 1, 1 << 26));
  if (options) {
    shellsmooth::v1::SmoothOptions in;
    if (!in.ParseFromArray(body, body_size)) return 0;
    auto converted = shellsmooth::FromProto(in);
    if (!converted.ok()) return 0;
    shellsmooth::v1::SmoothOptions back;
    shellsmooth::ToProto(*converted, &back);
    if (!shellsmooth::FromProto(back).ok()) std::abort();  // accepted options stay accepted
    return 0;
  }
  shellsmooth::v1::MeshDocument in;
  if (!in.ParseFromArray(body, body_size)) return 0;
  if (shellsmooth::DecodedBytes(in) < 0) std::abort();
  auto doc = shellsmooth::FromProto(in);
  if (!doc.ok()) return 0;
  const shellsmooth::v1::MeshDocument back = shellsmooth::ToProto(*doc);
  if (back.node_blocks_size() != in.node_blocks_size() ||
      back.element_blocks_size() != in.element_blocks_size()) {
    std::abort();
  }
  for (int i = 0; i < in.element_blocks_size(); ++i) {
    if (back.element_blocks(i).node_tags_size() != in.element_blocks(i).node_tags_size()) {
      std::abort();
    }
  }
  return 0;
}
