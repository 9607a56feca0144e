// libFuzzer target: ReadMsh on arbitrary bytes must return a status (never crash, hang, leak
// or read out of bounds); a document it accepts must be writable and read back equal in size.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  auto doc = shellsmooth::ReadMsh(content, "fuzz");
  if (!doc.ok()) return 0;
  auto image = shellsmooth::WriteMshToString(*doc);
  if (!image.ok()) std::abort();  // everything the reader accepts must be writable
  auto again = shellsmooth::ReadMsh(*image, "fuzz-rewrite");
  if (!again.ok() || again->node_blocks.size() != doc->node_blocks.size() ||
      again->element_blocks.size() != doc->element_blocks.size()) {
    std::abort();
  }
  return 0;
}
