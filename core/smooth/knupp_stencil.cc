#include "core/smooth/knupp_stencil.h"

#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Dense>

#include "absl/strings/str_format.h"

namespace shellsmooth {
namespace {

// Relative threshold below which a singular value counts as zero. The reference positions are
// O(1) and exact up to rounding, so genuine rank deficiency shows up as ~1e-16.
constexpr double kRankTolerance = 1e-9;

int ModelSize(StencilModel model) {
  switch (model) {
    case StencilModel::kFullQuadratic:
      return 5;
    case StencilModel::kNoCrossTerm:
      return 4;
    case StencilModel::kIsotropic:
      return 3;
  }
  return 0;
}

// Row of the Taylor model x_m − x_0 ≈ ∇x·ρ + ½ ρᵀHρ in the model's unknowns.
Eigen::RowVectorXd ModelRow(const Vec2& r, StencilModel model) {
  Eigen::RowVectorXd row(ModelSize(model));
  const double x = r.x(), y = r.y();
  switch (model) {
    case StencilModel::kFullQuadratic:
      row << x, y, 0.5 * x * x, x * y, 0.5 * y * y;
      break;
    case StencilModel::kNoCrossTerm:
      row << x, y, 0.5 * x * x, 0.5 * y * y;
      break;
    case StencilModel::kIsotropic:
      row << x, y, 0.5 * (x * x + y * y);
      break;
  }
  return row;
}

// Expansion of the model's unknowns into the five derivatives (5 × model size).
using Expansion = Eigen::Matrix<double, 5, Eigen::Dynamic, 0, 5, 5>;
Expansion ModelExpansion(StencilModel model) {
  Expansion e = Expansion::Zero(5, ModelSize(model));
  switch (model) {
    case StencilModel::kFullQuadratic:
      e.setIdentity();
      break;
    case StencilModel::kNoCrossTerm:
      e(kDXi, 0) = e(kDEta, 1) = e(kDXiXi, 2) = e(kDEtaEta, 3) = 1.0;
      break;
    case StencilModel::kIsotropic:
      e(kDXi, 0) = e(kDEta, 1) = e(kDXiXi, 2) = e(kDEtaEta, 2) = 1.0;
      break;
  }
  return e;
}

struct PseudoInverse {
  Eigen::MatrixXd pinv;       // cols × rows
  Eigen::MatrixXd nullspace;  // cols × (cols − rank)
  int rank = 0;
};

PseudoInverse ComputePseudoInverse(const Eigen::MatrixXd& a) {
  PseudoInverse out;
  const int cols = static_cast<int>(a.cols());
  if (a.rows() == 0) {
    out.pinv = Eigen::MatrixXd::Zero(cols, 0);
    out.nullspace = Eigen::MatrixXd::Identity(cols, cols);
    return out;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double tol = kRankTolerance * std::max(1.0, s.size() > 0 ? s(0) : 0.0);
  int rank = 0;
  while (rank < s.size() && s(rank) > tol) ++rank;
  out.rank = rank;
  out.pinv = svd.matrixV().leftCols(rank) *
             s.head(rank).cwiseInverse().asDiagonal() *
             svd.matrixU().leftCols(rank).transpose();
  out.nullspace = svd.matrixV().rightCols(cols - rank);
  return out;
}

// Prioritised least squares: z minimises |A2 z − d2| among the minimisers of |A1 z − d1|.
// Returns Z with z = Z [d1; d2], or nullopt when [A1; A2] cannot determine z.
std::optional<Eigen::MatrixXd> PrioritisedLeastSquares(const Eigen::MatrixXd& a1,
                                                       const Eigen::MatrixXd& a2) {
  const int p = static_cast<int>(a1.cols());
  const int k1 = static_cast<int>(a1.rows());
  const int k2 = static_cast<int>(a2.rows());
  const PseudoInverse first = ComputePseudoInverse(a1);
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(p, k1 + k2);
  if (first.rank == p) {
    z.leftCols(k1) = first.pinv;
    return z;
  }
  if (k2 == 0) return std::nullopt;
  const Eigen::MatrixXd m = a2 * first.nullspace;
  const PseudoInverse second = ComputePseudoInverse(m);
  if (second.rank != p - first.rank) return std::nullopt;
  z.leftCols(k1) = first.pinv - first.nullspace * second.pinv * a2 * first.pinv;
  z.rightCols(k2) = first.nullspace * second.pinv;
  return z;
}

}  // namespace

absl::StatusOr<ReferenceStencil> ComputeReferenceStencil(std::span<const uint8_t> fan_sizes) {
  const int k = static_cast<int>(fan_sizes.size());
  if (k < 2) {
    return absl::InvalidArgumentError(
        absl::StrFormat("a node fan needs at least 2 elements, got %d", k));
  }
  double ideal_sum = 0.0;
  int quads = 0;
  for (int e = 0; e < k; ++e) {
    if (fan_sizes[e] != 3 && fan_sizes[e] != 4) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "fan element %d has %d corners; only triangles and quads are supported", e,
          fan_sizes[e]));
    }
    // Optimal interior angle π(1 − 2/n) of a regular n-gon.
    ideal_sum += std::numbers::pi * (1.0 - 2.0 / fan_sizes[e]);
    quads += fan_sizes[e] == 4 ? 1 : 0;
  }
  const double scale = 2.0 * std::numbers::pi / ideal_sum;

  ReferenceStencil out;
  out.positions.resize(k + quads);
  std::vector<double> phi(k + 1, 0.0);
  for (int e = 0; e < k; ++e) {
    phi[e + 1] = phi[e] + scale * std::numbers::pi * (1.0 - 2.0 / fan_sizes[e]);
  }
  for (int e = 0; e < k; ++e) out.positions[e] = Vec2(std::cos(phi[e]), std::sin(phi[e]));
  for (int e = 0, q = k; e < k; ++e) {
    if (fan_sizes[e] != 4) continue;
    // Opposite corner of the quad spanned by edge neighbours e and e+1 (parallelogram).
    out.positions[q++] = Vec2(std::cos(phi[e]) + std::cos(phi[e + 1]),
                              std::sin(phi[e]) + std::sin(phi[e + 1]));
  }

  for (StencilModel model : {StencilModel::kFullQuadratic, StencilModel::kNoCrossTerm,
                             StencilModel::kIsotropic}) {
    const int p = ModelSize(model);
    Eigen::MatrixXd a1(k, p), a2(quads, p);
    for (int m = 0; m < k; ++m) a1.row(m) = ModelRow(out.positions[m], model);
    for (int m = 0; m < quads; ++m) a2.row(m) = ModelRow(out.positions[k + m], model);
    const std::optional<Eigen::MatrixXd> z = PrioritisedLeastSquares(a1, a2);
    if (!z.has_value()) continue;
    const Eigen::MatrixXd w = ModelExpansion(model) * *z;  // 5 × points
    out.model = model;
    out.weights.resize(k + quads);
    out.center.fill(0.0);
    for (int m = 0; m < k + quads; ++m) {
      for (int d = 0; d < 5; ++d) {
        // Exact zeros where symmetry demands them keep cached stencils bit-reproducible.
        const double v = std::abs(w(d, m)) < 1e-14 ? 0.0 : w(d, m);
        out.weights[m][d] = v;
        out.center[d] -= v;
      }
    }
    return out;
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "a fan of %d elements does not determine even the gradient of the map", k));
}

absl::StatusOr<const ReferenceStencil*> ReferenceStencilCache::Get(
    std::span<const uint8_t> fan_sizes) {
  std::vector<uint8_t> key(fan_sizes.begin(), fan_sizes.end());
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second.get();
  absl::StatusOr<ReferenceStencil> stencil = ComputeReferenceStencil(fan_sizes);
  if (!stencil.ok()) return stencil.status();
  auto owned = std::make_unique<ReferenceStencil>(*std::move(stencil));
  const ReferenceStencil* ptr = owned.get();
  cache_.emplace(std::move(key), std::move(owned));
  return ptr;
}

absl::StatusOr<NodeFan> BuildNodeFan(int32_t node,
                                     std::span<const std::array<int32_t, 4>> elements,
                                     std::span<const int32_t> adjacent) {
  const int k = static_cast<int>(adjacent.size());
  if (k < 2) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "free node %d has %d adjacent element(s); an interior node needs a closed fan", node,
        k));
  }
  struct Corner {
    int32_t element, next, prev, opposite;
    uint8_t size;
  };
  std::vector<Corner> corners;
  corners.reserve(k);
  int start = 0;
  for (int i = 0; i < k; ++i) {
    const std::array<int32_t, 4>& el = elements[adjacent[i]];
    const int nv = el[3] < 0 ? 3 : 4;
    int p = -1;
    for (int c = 0; c < nv; ++c) {
      if (el[c] == node) p = c;
    }
    if (p < 0) {
      return absl::InternalError(absl::StrFormat(
          "element %d is listed as adjacent to node %d but does not contain it", adjacent[i],
          node));
    }
    corners.push_back({adjacent[i], el[(p + 1) % nv], el[(p + nv - 1) % nv],
                       nv == 4 ? el[(p + 2) % 4] : -1, static_cast<uint8_t>(nv)});
    if (adjacent[i] < adjacent[start]) start = i;
  }
  NodeFan fan;
  fan.elements.reserve(k);
  fan.sizes.reserve(k);
  fan.points.reserve(k + 4);
  std::vector<uint8_t> used(k, 0);
  std::vector<int> order;
  order.reserve(k);
  int cur = start;
  for (int step = 0; step < k; ++step) {
    used[cur] = 1;
    order.push_back(cur);
    fan.elements.push_back(corners[cur].element);
    fan.sizes.push_back(corners[cur].size);
    fan.points.push_back(corners[cur].next);
    // The CCW successor shares the edge (node, prev): its `next` is our `prev`.
    int succ = -1;
    for (int j = 0; j < k; ++j) {
      if (corners[j].next != corners[cur].prev) continue;
      if (succ >= 0) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "free node %d: edge to node %d is shared by elements %d and %d with the same "
            "orientation (non-manifold or inconsistently oriented fan)",
            node, corners[cur].prev, corners[succ].element, corners[j].element));
      }
      succ = j;
    }
    if (succ < 0) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "free node %d: the fan is open at edge to node %d of element %d (a node on the "
          "patch boundary must be fixed, or elements are inconsistently oriented)",
          node, corners[cur].prev, corners[cur].element));
    }
    if (step + 1 < k && used[succ]) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "free node %d: its %d adjacent elements form more than one fan (non-manifold node)",
          node, k));
    }
    if (step + 1 == k && succ != start) {
      return absl::FailedPreconditionError(
          absl::StrFormat("free node %d: its fan does not close", node));
    }
    cur = succ;
  }
  // Opposite quad corners in fan order, after the k edge neighbours.
  for (int i : order) {
    if (corners[i].size == 4) fan.points.push_back(corners[i].opposite);
  }
  return fan;
}

}  // namespace shellsmooth
