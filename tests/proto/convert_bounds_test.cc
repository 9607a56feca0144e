// proto/convert/smoothing_convert.h: the sizes of a mesh document from the wire are checked
// against each other in 64-bit arithmetic, so a count crafted to wrap a 32-bit product is
// refused instead of being trusted.
#include <gtest/gtest.h>

#include <cstdint>

#include "proto/convert/smoothing_convert.h"
#include "shellsmooth/v1/mesh.pb.h"

namespace shellsmooth {
namespace {

// Gmsh type 98 has 1000 nodes per element; 4'294'968 elements of it need 4'294'968'000 node
// tags, which is 704 modulo 2^32: a 32-bit product would accept 704 node tags.
constexpr int kType = 98;
constexpr int kPerElement = 1000;
constexpr int64_t kElements = 4'294'968;
constexpr int64_t kWrapped = kElements * kPerElement - (int64_t{1} << 32);

TEST(ConvertBoundsTest, NodeTagCountThatWrapsA32BitProductIsRefused) {
  static_assert(kWrapped == 704);
  v1::MeshDocument doc;
  v1::ElementBlock* block = doc.add_element_blocks();
  block->set_entity_dim(2);
  block->set_entity_tag(1);
  block->set_element_type(kType);
  block->mutable_tags()->Reserve(static_cast<int>(kElements));
  for (int64_t i = 1; i <= kElements; ++i) block->add_tags(i);
  for (int64_t i = 1; i <= kWrapped; ++i) block->add_node_tags(i);
  absl::StatusOr<MshDocument> out = FromProto(doc);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(out.status().message().find("element block 0"), absl::string_view::npos)
      << out.status();
  EXPECT_NE(out.status().message().find("4294968 elements of 1000 nodes but 704 node tags"),
            absl::string_view::npos)
      << out.status();
}

// The same for node coordinates: 3 per tag.
TEST(ConvertBoundsTest, CoordinateCountMustBeThreePerNode) {
  v1::MeshDocument doc;
  v1::NodeBlock* block = doc.add_node_blocks();
  block->set_entity_dim(2);
  block->set_entity_tag(1);
  for (int64_t i = 1; i <= 4; ++i) block->add_tags(i);
  for (int i = 0; i < 11; ++i) block->add_xyz(0.5 * i);
  absl::StatusOr<MshDocument> out = FromProto(doc);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(out.status().message().find("has 4 tags but 11 coordinates"), absl::string_view::npos)
      << out.status();
}

}  // namespace
}  // namespace shellsmooth
