// Checks the tests of whole smoothing runs share: the stage's name for test names and output,
// and "every node on its entity" of an output against its input.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/geometry/mesh_binding.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/pipeline/smooth_options.h"
#include "gtest/gtest.h"

namespace shellsmooth::testing {

inline std::string StageName(SmoothStage s) {
  switch (s) {
    case SmoothStage::kGlobal:
      return "global";
    case SmoothStage::kLocal:
      return "local";
    case SmoothStage::kBoth:
      return "both";
  }
  return "unknown";
}

// `out` (smoothed from `in`, same nodes) located afresh on `geometry`: face nodes within 1e-6 of
// the model diagonal of their face, curve nodes within that plus `max_lift_deviation` (the
// Hermite lift, SmoothResult::max_lift_deviation) of their polyline, vertex nodes bit-identical.
// The first 10 offenders are named.
inline ::testing::AssertionResult NodesOnTheirEntities(
    const ShellMesh& in, const ShellMesh& out,
    const std::shared_ptr<const PreparedGeometry>& geometry, double max_lift_deviation) {
  auto bound = MeshBinding::Bind(out, geometry);
  if (!bound.ok()) return ::testing::AssertionFailure() << bound.status();
  const double on = 1e-6 * geometry->diagonal;
  const double on_curve = on + max_lift_deviation;
  int off = 0;
  ::testing::AssertionResult failure = ::testing::AssertionFailure();
  for (int32_t i = 0; i < out.NumNodes() && off < 10; ++i) {
    const NodeLocation& loc = bound->locations()[i];
    if (loc.dim == EntityDim::kVertex && !(out.xyz[i] == in.xyz[i])) {
      failure << "vertex node " << out.node_tags[i] << " moved; ";
      ++off;
    } else if ((loc.dim == EntityDim::kFace && loc.distance > on) ||
               (loc.dim == EntityDim::kCurve && loc.distance > on_curve)) {
      failure << EntityDimName(loc.dim) << " node " << out.node_tags[i] << " is " << loc.distance
              << " off its entity; ";
      ++off;
    }
  }
  return off == 0 ? ::testing::AssertionSuccess() : failure;
}

}  // namespace shellsmooth::testing
