// Peak heap of decoding a packed MeshDocument sent in chunks (counting allocator): each chunk is
// parsed from its wire bytes, appended to the document and dropped, so the peak is the document
// plus one chunk — never a merged message or a re-serialised copy (docs/formats.md "Memory").
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "proto/convert/smoothing_convert.h"
#include "tests/io_memory/counting_allocator.h"
#include "tests/io_memory/model_bytes.h"

namespace shellsmooth::testing {
namespace {

// Wire bytes of `chunks` chunks of `nodes_per_chunk` nodes and a quad per 4 nodes each.
std::vector<std::string> WireChunks(int chunks, int nodes_per_chunk) {
  std::vector<std::string> wire;
  int64_t tag = 1;
  for (int c = 0; c < chunks; ++c) {
    v1::MeshDocument doc;
    if (c == 0) {
      v1::SurfaceEntity* s = doc.mutable_entities()->add_surfaces();
      s->set_tag(1);
    }
    v1::NodeBlock* nodes = doc.add_node_blocks();
    nodes->set_entity_dim(2);
    nodes->set_entity_tag(1);
    v1::ElementBlock* quads = doc.add_element_blocks();
    quads->set_entity_dim(2);
    quads->set_entity_tag(1);
    quads->set_element_type(3);
    for (int i = 0; i < nodes_per_chunk; ++i, ++tag) {
      nodes->add_tags(tag);
      for (int k = 0; k < 3; ++k) nodes->add_xyz(0.5 * static_cast<double>(tag + k));
      if (i % 4 == 3) {
        quads->add_tags(tag / 4);
        for (int64_t n = tag - 3; n <= tag; ++n) quads->add_node_tags(n);
      }
    }
    wire.push_back(doc.SerializeAsString());
  }
  return wire;
}

TEST(MeshDocumentMemory, ChunkByChunkHoldsTheDocumentAndOneChunk) {
  const std::vector<std::string> wire = WireChunks(/*chunks=*/40, /*nodes_per_chunk=*/60000);
  int64_t largest_chunk = 0;
  for (const std::string& w : wire) largest_chunk = std::max<int64_t>(largest_chunk, w.size());
  const HeapPeak peak;
  MshDocument doc;
  int64_t expected = 0;
  for (size_t c = 0; c < wire.size(); ++c) {
    v1::MeshDocument chunk;
    ASSERT_TRUE(chunk.ParseFromString(wire[c]));
    expected += DecodedBytes(chunk);
    const int64_t before = LiveHeapBytes();
    ASSERT_TRUE(AppendFromProto(chunk, static_cast<int64_t>(c), &doc).ok());
    // DecodedBytes is what to reserve before decoding a chunk: it bounds what the chunk adds
    // (up to the growth of the vector of blocks).
    EXPECT_LE(LiveHeapBytes() - before, DecodedBytes(chunk) + (int64_t{64} << 10)) << "chunk " << c;
  }
  const int64_t model = ModelBytes(doc);
  std::cout << wire.size() << " chunks of up to " << largest_chunk << " bytes: document "
            << model << " bytes, DecodedBytes " << expected << ", peak heap "
            << peak.PeakGrowth() << " bytes\n";
  EXPECT_GE(expected, model);
  EXPECT_LE(expected, model + 64 * static_cast<int64_t>(wire.size()) * 2);
  // The document, one parsed chunk (8 bytes a value: at most 8 times its wire size for
  // one-byte varints) and the block vectors' growth.
  EXPECT_LE(peak.PeakGrowth(), 2 * model + 8 * largest_chunk);
  EXPECT_EQ(doc.node_blocks.size(), wire.size());
}

// One whole document: FromProto holds the message and the document, nothing more.
TEST(MeshDocumentMemory, WholeDocumentIsCopiedOnce) {
  const std::vector<std::string> wire = WireChunks(1, 500000);
  v1::MeshDocument message;
  ASSERT_TRUE(message.ParseFromString(wire[0]));
  const HeapPeak peak;
  absl::StatusOr<MshDocument> doc = FromProto(message);
  ASSERT_TRUE(doc.ok()) << doc.status();
  const int64_t model = ModelBytes(*doc);
  EXPECT_LE(peak.PeakGrowth(), model + (int64_t{1} << 16));
}

}  // namespace
}  // namespace shellsmooth::testing
