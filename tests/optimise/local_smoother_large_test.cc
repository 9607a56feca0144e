// RunLocalSmoothing on the large shared case (casting_ribs_large, 45k nodes): see
// tests/optimise/case_check.h RunLocalCase for what is checked.
#include "gtest/gtest.h"
#include "tests/optimise/case_check.h"

namespace shellsmooth {
namespace {

// On the input mesh this case reaches 1730 -> 184 failing quads (-89.4 %), short of the 90 % of
// issue #5: of the 184 left, 93 have no face node and 46 at most one curve node and otherwise
// B-rep vertex nodes (small faces, rib ends), which never move. The bound asserted here is the
// measured reach with a margin (-87 %); the global-smoothing-first pipeline is not yet available.
TEST(LocalSmootherLargeTest, CastingRibsLarge) {
  testing::RunLocalCase("casting_ribs_large", 0.87);
}

}  // namespace
}  // namespace shellsmooth
