// The Aitken extrapolation of the global stage's edge steps (GlobalSmoothOptions::
// edge_extrapolation).
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/smooth/global_driver.h"

namespace shellsmooth::global_smoothing {

// Signed arc-length step of curve node v from the snapshot to now (closed curves: the shorter
// way round); 0 when v is not on a curve or changed curves.
double Driver::ArcStep(int32_t v) const {
  const NodeLocation& now = binding_.locations()[v];
  const NodeLocation& then = prev_loc_[v];
  if (now.dim != EntityDim::kCurve || then.dim != EntityDim::kCurve || now.entity != then.entity) {
    return 0.0;
  }
  const CurveLocator* curve = geometry_.index.curve(now.entity);
  if (curve == nullptr) return 0.0;
  double d = curve->ArcLength(now.segment, now.tau) - curve->ArcLength(then.segment, then.tau);
  if (curve->closed()) {
    const double len = curve->Length();
    d = std::remainder(d, len);
  }
  return d;
}

// The coupled edge/face iteration is a block Gauss–Seidel: each edge stage moves a curve's nodes
// only part of the way, because the face nodes next to them are held where they are, and the face
// stage then follows. On long curves that contraction is slow (docs/benchmarks.md "Edge
// extrapolation") and the steps of consecutive iterations point the same way. Where a chain's step
// s_k is nearly parallel to its previous step s_{k-1} (cosine > 0.9) with ratio r = s_k·s_{k-1} /
// |s_{k-1}|² in (0, 1), the geometric tail r/(1−r)·s_k is added at once (factor capped by
// GlobalSmoothOptions::edge_extrapolation), along the curve's arc length. A fixed point (no step)
// is never changed, and a repair after the extrapolation restores the stage's own positions, not
// the previous iteration's. A node the extrapolation would take beyond its move limit stops at
// it (ClampOnCurve).
void Driver::Extrapolate(const std::vector<uint8_t>& active_chains) {
  const auto& chains = edge_->chains();
  auto& locs = binding_.mutable_locations();
  if (last_step_.size() != mesh_.xyz.size()) last_step_.assign(mesh_.xyz.size(), 0.0);
  // This stage's arc steps, measured against the stage's snapshot before it is replaced.
  std::vector<std::vector<double>> steps(chains.size());
  for (size_t c = 0; c < chains.size(); ++c) {
    for (int32_t v : chains[c].nodes) {
      steps[c].push_back(active_chains[c] && !locked_[v] ? ArcStep(v) : 0.0);
    }
  }
  Snapshot();
  std::vector<int32_t> moved;
  for (size_t c = 0; c < chains.size(); ++c) {
    const std::vector<int32_t>& nodes = chains[c].nodes;
    double dot = 0.0, prev2 = 0.0, now2 = 0.0, largest_rel = 0.0;
    for (size_t k = 0; k < nodes.size(); ++k) {
      const double prev = last_step_[nodes[k]];
      dot += steps[c][k] * prev;
      prev2 += prev * prev;
      now2 += steps[c][k] * steps[c][k];
      last_step_[nodes[k]] = steps[c][k];
      const double h = topo_.h[nodes[k]];
      if (h > 0) largest_rel = std::max(largest_rel, std::abs(steps[c][k]) / h);
    }
    if (!(prev2 > 0.0) || !(now2 > 0.0)) continue;
    // A chain whose step is already below the convergence threshold is left alone: its
    // extrapolated tail could only push it (and its faces) back above it.
    if (largest_rel < options_.convergence) continue;
    const double r = dot / prev2;
    if (!(dot > 0.9 * std::sqrt(prev2 * now2)) || !(r < 1.0)) continue;
    const double factor = std::min(r / (1.0 - r), options_.edge_extrapolation);
    for (size_t k = 0; k < nodes.size(); ++k) {
      const int32_t v = nodes[k];
      if (steps[c][k] == 0.0) continue;
      NodeLocation& loc = locs[v];
      const CurveLocator* curve = geometry_.index.curve(loc.entity);
      if (curve == nullptr) continue;
      const double length = curve->Length();
      double arc = curve->ArcLength(loc.segment, loc.tau) + factor * steps[c][k];
      arc =
          curve->closed() ? arc - length * std::floor(arc / length) : std::clamp(arc, 0.0, length);
      const CurvePoint q = ClampOnCurve(v, loc.entity, *curve, curve->AtArcLength(arc));
      loc.segment = q.segment;
      loc.tau = q.tau;
      mesh_.xyz[v] = q.point;
      moved.push_back(v);
    }
  }
  stats_.restored_nodes += Repair(std::move(moved));
}

}  // namespace shellsmooth::global_smoothing
