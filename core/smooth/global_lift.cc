// The cubic Hermite lift of the global stage (core/smooth/global_smoother.h, hermite_lift.h):
// after the iterations, every free curve node moves from its polyline onto the C¹ curve through
// the polyline's points, capped at kMaxLiftRel × its shortest element edge and never beyond its
// move limit; a repair undoes the lifts that would break an element.
#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <vector>

#include "core/quality/metrics.h"
#include "core/smooth/global_driver.h"
#include "core/smooth/hermite_lift.h"

namespace shellsmooth::global_smoothing {

void Driver::HermiteLift() {
  if (!edge_) return;
  Snapshot();
  const auto& locs = binding_.locations();
  std::vector<std::optional<HermiteCurve>> curves(geometry_.brep.curves.size());
  std::vector<uint8_t> tried(geometry_.brep.curves.size(), 0);
  std::vector<int32_t> lifted;
  for (const EdgeChain& chain : edge_->chains()) {
    for (int32_t v : chain.nodes) {
      const NodeLocation& loc = locs[v];
      if (locked_[v] || loc.dim != EntityDim::kCurve) continue;
      const int32_t ci = loc.entity;
      if (!tried[ci]) {
        tried[ci] = 1;
        const CurveLocator* locator = geometry_.index.curve(ci);
        if (locator != nullptr) {
          auto h = HermiteCurve::Create(locator->points(), locator->closed());
          if (h.ok()) curves[ci].emplace(std::move(*h));
        }
      }
      if (!curves[ci] || loc.segment < 0 || loc.segment >= curves[ci]->num_segments()) continue;
      Vec3 x = curves[ci]->Evaluate(loc.segment, std::clamp(loc.tau, 0.0, 1.0));
      // Cap the lift at kMaxLiftRel × the shortest edge of the node's elements, so that the output
      // stays within MeshBinding's location tolerance (1 % of that edge) and can be bound and
      // smoothed again.
      double shortest = std::numeric_limits<double>::infinity();
      for (int32_t k = topo_.ne_off[v]; k < topo_.ne_off[v + 1]; ++k) {
        std::array<Vec3, 4> p;
        const int32_t e = topo_.ne_idx[k];
        const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
        shortest = std::min(
            shortest, quality::MinEdgeLength(quality::Corners(p.data(), static_cast<size_t>(nc))));
      }
      const Vec3 offset = x - mesh_.xyz[v];
      const double cap = kMaxLiftRel * shortest;
      if (offset.norm() > cap) x = mesh_.xyz[v] + offset * (cap / offset.norm());
      if (x == mesh_.xyz[v]) continue;
      // Move limit: a lifted node is measured at its closest point on the polyline (a fresh
      // Bind of the output locates it there); a lift that moves that point beyond the limit is
      // not made.
      if (const MoveLimit* limit = options_.move_limit.get();
          limit != nullptr && limit->start_curve(v) == ci &&
          !(limit->MovedAtPoint(v, x, loc, geometry_.index.curve(ci)) <= limit->limit(v))) {
        continue;
      }
      mesh_.xyz[v] = x;
      lifted.push_back(v);
    }
  }
  std::sort(lifted.begin(), lifted.end());
  lifted.erase(std::unique(lifted.begin(), lifted.end()), lifted.end());
  stats_.lift_undone = Repair(lifted);
  double dev = 0.0;
  for (int32_t v : lifted) dev = std::max(dev, (mesh_.xyz[v] - prev_xyz_[v]).norm());
  stats_.max_lift_deviation = dev;
}

}  // namespace shellsmooth::global_smoothing
