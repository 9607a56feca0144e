// Failing elements that no node move can fix ("locked"; docs/algorithms.md §7.9): they need
// remeshing, not smoothing, and the report names them.
//
// A target metric depends on an element's own corners only. An element failing `target` is
// locked when every corner lies on a B-rep vertex (nothing moves), or when its movable corners
// are all curve nodes and no sampled position of them makes it pass without inverting it. Each
// curve node is sampled over its whole curve — a relaxation: its chain neighbours could be
// pushed along — keeping the order of two nodes on one open curve (no move reorders a chain).
// Constraints are ignored (a relaxation too), so a locked element fails under any constraints.
// Elements with a face node or more than two curve corners are never locked here (a face node
// reaches a 2D region, which is not sampled; three or four curve corners would be sampled too
// coarsely). "No sampled position" is a proof up to the sampling: `max_samples` positions per
// element on a regular grid of the curve parameters (one curve corner: 10^4 points along its
// curve; two: 100 × 100).
#pragma once

#include <cstdint>
#include <vector>

#include "core/common/types.h"
#include "core/geometry/mesh_binding.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/criteria.h"
#include "core/quality/metric_bound.h"

namespace shellsmooth {

// The locked elements among `failing` (element indices failing `target`), in the order given.
// `reference_normals`: one per element (ComputeReferenceNormals), for the inversion test.
std::vector<int32_t> LockedFailures(const ShellMesh& mesh, const MeshBinding& binding,
                                    const MetricBound& target,
                                    const std::vector<Vec3>& reference_normals,
                                    const std::vector<int32_t>& failing, int max_samples = 10000);
// The same for elements failing a criteria set: locked when no sampled position makes them meet
// every criterion that applies.
std::vector<int32_t> LockedFailures(const ShellMesh& mesh, const MeshBinding& binding,
                                    const quality::CriteriaSet& criteria,
                                    const std::vector<Vec3>& reference_normals,
                                    const std::vector<int32_t>& failing, int max_samples = 10000);

}  // namespace shellsmooth
