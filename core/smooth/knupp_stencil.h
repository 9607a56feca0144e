// Finite-difference stencils for Knupp's variational smoothing on unstructured 2D meshes
// (paper §4.4, Fig. 5; docs/algorithms.md §2.4 "Generalised stencil").
//
// For a node with a closed fan of triangles and quads, every vertex of the fan's elements is
// placed at an ideal reference position (ξ,η) around the node at the origin: each element gets
// its optimal corner angle (60° triangle, 90° quad), the angles are rescaled to sum to 2π, edge
// neighbours sit on the unit circle and a quad's opposite corner completes the parallelogram
// (p_next + p_prev, i.e. (1,1) for a unit square). The first edge neighbour of the first fan
// element is at θ = 0 (grid lines map to the reference axes, which the Orthogonality principle
// needs). The five derivatives x_ξ, x_η, x_ξξ, x_ξη, x_ηη are then least-squares fitted to
// x_m − x_0 ≈ ∇x·ρ_m + ½ ρ_mᵀ (∇²x) ρ_m.
//
// The fit is *prioritised* (lexicographic): edge neighbours are fitted first; the opposite quad
// corners only determine what the edge neighbours leave undetermined. This reproduces exactly
//   * the circle formulas of docs/algorithms.md §2.4 for k ≥ 5 edge neighbours (all extra points
//     are ignored because the edge neighbours already determine every derivative), and
//   * the standard 9-point stencil for the regular node with four quads (the diagonals only
//     fix x_ξη = (x_NE − x_NW + x_SW − x_SE)/4),
// which a plain least-squares fit over all points would not. Where the points cannot determine
// the full quadratic model the model is reduced, always keeping linear maps exact:
//   * kNoCrossTerm: x_ξη := 0 (e.g. k = 4 triangles: "drop the T12 term");
//   * kIsotropic: x_ξξ = x_ηη, x_ξη := 0 (e.g. k = 3 triangles: the isotropic part W_m = T11+T22).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "core/common/types.h"

namespace shellsmooth {

// Indices of the five derivatives in a DerivativeWeights array.
inline constexpr int kDXi = 0;
inline constexpr int kDEta = 1;
inline constexpr int kDXiXi = 2;
inline constexpr int kDXiEta = 3;
inline constexpr int kDEtaEta = 4;

// Weights of one point in the five derivative formulas, e.g. x_ξ = Σ_m w_m[kDXi] x_m.
using DerivativeWeights = std::array<double, 5>;

// Which Taylor model the stencil's points could determine (see the file comment).
enum class StencilModel : uint8_t { kFullQuadratic, kNoCrossTerm, kIsotropic };

// Stencil of one fan topology in reference space. Point order: the k edge neighbours in CCW
// order (point e = the first edge neighbour of fan element e), then the opposite corner of each
// quad of the fan, in fan order. A derivative is Σ_m weights[m][d] x_m + center[d] x_0, where
// center[d] = −Σ_m weights[m][d] (constants are reproduced exactly).
struct ReferenceStencil {
  std::vector<Vec2> positions;             // reference (ξ,η) of each point, node at the origin
  std::vector<DerivativeWeights> weights;  // per point
  DerivativeWeights center{};              // weight of the node itself
  StencilModel model = StencilModel::kFullQuadratic;
};

// Computes the stencil of a fan given the corner counts (3 or 4) of its elements in CCW order.
// Errors: InvalidArgument for fewer than 2 elements, a corner count other than 3/4, or a fan
// whose points cannot even determine the gradient.
absl::StatusOr<ReferenceStencil> ComputeReferenceStencil(std::span<const uint8_t> fan_sizes);

// Caches ComputeReferenceStencil per fan topology (the sequence of corner counts). Not
// thread-safe; one cache per smoothing call or per thread. Returned pointers stay valid for the
// cache's lifetime.
class ReferenceStencilCache {
 public:
  absl::StatusOr<const ReferenceStencil*> Get(std::span<const uint8_t> fan_sizes);
  size_t size() const { return cache_.size(); }

 private:
  absl::flat_hash_map<std::vector<uint8_t>, std::unique_ptr<ReferenceStencil>> cache_;
};

// The closed, CCW-ordered fan of elements around one node of a mesh patch.
struct NodeFan {
  std::vector<int32_t> elements;  // fan elements in CCW order around the node
  std::vector<uint8_t> sizes;     // corner count (3/4) of each fan element
  std::vector<int32_t> points;    // node indices in ReferenceStencil point order
};

// Builds the fan of `node` from the elements adjacent to it (`adjacent` = indices into
// `elements`; element = up to 4 CCW node indices, [3] = -1 for triangles). The fan starts at
// the smallest adjacent element index, so it is deterministic.
// Errors: FailedPrecondition naming the node when the fan is open (node on the patch boundary),
// non-manifold, or inconsistently oriented.
absl::StatusOr<NodeFan> BuildNodeFan(int32_t node,
                                     std::span<const std::array<int32_t, 4>> elements,
                                     std::span<const int32_t> adjacent);

}  // namespace shellsmooth
