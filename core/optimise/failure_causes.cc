#include "core/optimise/failure_causes.h"

#include <algorithm>

#include "core/optimise/local_smoother_state.h"

namespace shellsmooth {

std::string_view FailureCauseName(FailureCause cause) {
  switch (cause) {
    case FailureCause::kHeld:
      return "held";
    case FailureCause::kCornersOnVertices:
      return "corners on vertices";
    case FailureCause::kNoPosition:
      return "no position";
    case FailureCause::kNeighbourInverts:
      return "neighbour inverts";
    case FailureCause::kNeighbourConstraint:
      return "neighbour constraint";
    case FailureCause::kNeighbourFails:
      return "neighbour fails";
    case FailureCause::kNotAccepted:
      return "not accepted";
  }
  return "unknown";
}

std::string_view FailureCauseRemedy(FailureCause cause) {
  switch (cause) {
    case FailureCause::kHeld:
      return "release the held corners, or remesh";
    case FailureCause::kCornersOnVertices:
    case FailureCause::kNoPosition:
      return "remesh locally (no move of its own nodes makes it pass)";
    case FailureCause::kNeighbourInverts:
    case FailureCause::kNeighbourFails:
      return "remesh the neighbourhood (fixing it breaks a neighbour)";
    case FailureCause::kNeighbourConstraint:
      return "relax the constraints, or remesh the neighbourhood";
    case FailureCause::kNotAccepted:
      return "more local iterations";
  }
  return "";
}

namespace local_smoothing {

FailureCause Smoother::Diagnose(int32_t e) {
  const std::vector<int32_t> free = FreeNodesOf(e);
  if (free.empty()) {
    const auto& en = mesh_.element_nodes[e];
    for (int k = 0; k < Corners(en); ++k) {
      if (binding_.locations()[en[k]].dim != EntityDim::kVertex) return FailureCause::kHeld;
    }
    return FailureCause::kCornersOnVertices;
  }
  RepairStarts starts;
  if (!PassingStarts(e, free, starts) || starts.empty()) return FailureCause::kNoPosition;
  // The neighbours at the best start (spaces_ and union_ are those of `free`).
  const std::vector<Vec3> saved = PositionsOf(free);
  std::vector<Placed> placed(free.size());
  bool inverts = false, constraint = false, fails = false;
  if (SetJoint(free, starts.front().second.data(), placed)) {
    for (size_t i = 0; i < union_.size(); ++i) {
      const int32_t f = union_[i];
      if (f == e) continue;
      const std::array<Vec3, 4> c = CornersOf(f);
      const quality::Corners p(c.data(), Corners(mesh_.element_nodes[f]));
      if (quality::IsInverted(p, normals_[f])) {
        inverts = true;
      } else if (!OwnValid(i)) {
        constraint = true;
      } else if (!union_failed_[i] && Fails(f, c)) {
        fails = true;
      }
    }
  }
  Restore(free, saved);
  if (inverts) return FailureCause::kNeighbourInverts;
  if (constraint) return FailureCause::kNeighbourConstraint;
  if (fails) return FailureCause::kNeighbourFails;
  return FailureCause::kNotAccepted;
}

}  // namespace local_smoothing
}  // namespace shellsmooth
