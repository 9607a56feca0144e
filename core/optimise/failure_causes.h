// Why an element still fails the local target after the local stage (docs/algorithms.md §7.10),
// and what would fix it. One cause per element, the first that applies:
//   held               no corner may move, and one is held by the job (fixed nodes: a deck's
//                      connection nodes, --fix-nodes, --fix-set, outside --select)
//   corners on vertices  no corner may move: every corner lies on a B-rep vertex
//   no position        its free corners, moved together within the repair search box (each
//                      within LocalOptimiserSettings::repair_reach of its local size, on its
//                      curve or face, within the move limit), reach no sampled position where
//                      the element passes the target without inverting or breaking a constraint
//                      it meets — even with its neighbours ignored
//   neighbour inverts / neighbour constraint / neighbour fails
//                      such a position exists, and at the best one found a neighbour would invert,
//                      break a constraint (or an extreme floor) it meets, or fail the target it
//                      passes (the first of these that any neighbour shows)
//   not accepted       such a position exists and harms no neighbour, but the schedule did not
//                      take it (its objective did not decrease)
#pragma once

#include <string_view>

namespace shellsmooth {

enum class FailureCause : unsigned char {
  kHeld,
  kCornersOnVertices,
  kNoPosition,
  kNeighbourInverts,
  kNeighbourConstraint,
  kNeighbourFails,
  kNotAccepted,
};
inline constexpr int kFailureCauses = 7;

// "held", "corners on vertices", "no position", "neighbour inverts", "neighbour constraint",
// "neighbour fails", "not accepted".
std::string_view FailureCauseName(FailureCause cause);
// What would fix elements failing for `cause`, in a few words (for reports).
std::string_view FailureCauseRemedy(FailureCause cause);

}  // namespace shellsmooth
