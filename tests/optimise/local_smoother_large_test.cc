// RunLocalSmoothing on the large bundled case (casting_ribs_large, 45k nodes): see
// tests/optimise/case_check.h RunLocalCase for what is checked.
#include "gtest/gtest.h"
#include "tests/optimise/case_check.h"

namespace shellsmooth {
namespace {

// On the input mesh this case reaches 1730 -> 105 failing quads (-93.9 %) with the count
// objective, joint and repair moves (121 without the repair moves; 184, -89.4 %, with
// single-node moves and Σ b² / eq. 17 only).
TEST(LocalSmootherLargeTest, CastingRibsLarge) {
  testing::RunLocalCase("casting_ribs_large", 0.90);
}

}  // namespace
}  // namespace shellsmooth
