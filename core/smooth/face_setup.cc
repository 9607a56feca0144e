// The preparation of a face patch for SmoothFace (core/smooth/face_prepared.h).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <span>
#include <utility>

#include "absl/strings/str_format.h"
#include "core/smooth/face_prepared.h"

namespace shellsmooth::face_smoothing {
namespace {

// The unique element edges as a node graph (CSR) with their uv lengths.
struct EdgeGraph {
  std::vector<int32_t> nn_offset, nn;
  std::vector<double> nn_length;
};

// Node → element adjacency (CSR) of p.
void BuildNodeElements(const FacePatch& patch, Prepared& p) {
  const int32_t nv = static_cast<int32_t>(patch.uv.size());
  const int32_t ne = static_cast<int32_t>(patch.elements.size());
  p.ne_offset.assign(nv + 1, 0);
  for (const auto& el : patch.elements) {
    for (int c = 0; c < (el[3] < 0 ? 3 : 4); ++c) ++p.ne_offset[el[c] + 1];
  }
  for (int32_t i = 0; i < nv; ++i) p.ne_offset[i + 1] += p.ne_offset[i];
  p.ne_elements.resize(p.ne_offset[nv]);
  {
    std::vector<int32_t> fill(p.ne_offset.begin(), p.ne_offset.end() - 1);
    for (int32_t e = 0; e < ne; ++e) {
      const auto& el = patch.elements[e];
      for (int c = 0; c < (el[3] < 0 ? 3 : 4); ++c) p.ne_elements[fill[el[c]]++] = e;
    }
  }
}

// The edge graph; p.reference_length and p.local_size (mean incident edge length).
EdgeGraph BuildEdgeGraph(const FacePatch& patch, const FaceSmoothOptions& o, Prepared& p) {
  const int32_t nv = static_cast<int32_t>(patch.uv.size());
  const int32_t ne = static_cast<int32_t>(patch.elements.size());
  EdgeGraph g;
  std::vector<std::pair<int32_t, int32_t>> edges;
  edges.reserve(static_cast<size_t>(ne) * 4);
  for (const auto& el : patch.elements) {
    const int n = el[3] < 0 ? 3 : 4;
    for (int c = 0; c < n; ++c) {
      const int32_t a = el[c], b = el[(c + 1) % n];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int32_t>& nn_offset = g.nn_offset;
  std::vector<int32_t>& nn = g.nn;
  std::vector<double>& nn_length = g.nn_length;
  nn_offset.assign(nv + 1, 0);
  nn.resize(edges.size() * 2);
  nn_length.resize(edges.size() * 2);
  for (const auto& [a, b] : edges) {
    ++nn_offset[a + 1];
    ++nn_offset[b + 1];
  }
  for (int32_t i = 0; i < nv; ++i) nn_offset[i + 1] += nn_offset[i];
  double length_sum = 0.0;
  {
    std::vector<int32_t> fill(nn_offset.begin(), nn_offset.end() - 1);
    for (const auto& [a, b] : edges) {
      const double len = (patch.uv[a] - patch.uv[b]).norm();
      length_sum += len;
      nn_length[fill[a]] = len;
      nn[fill[a]++] = b;
      nn_length[fill[b]] = len;
      nn[fill[b]++] = a;
    }
  }
  const double mean_edge = edges.empty() ? 0.0 : length_sum / static_cast<double>(edges.size());
  p.reference_length = o.reference_length > 0.0 ? o.reference_length : mean_edge;
  p.local_size.assign(nv, mean_edge);
  for (int32_t i = 0; i < nv; ++i) {
    const int32_t deg = nn_offset[i + 1] - nn_offset[i];
    if (deg == 0) continue;
    double s = 0.0;
    for (int32_t j = nn_offset[i]; j < nn_offset[i + 1]; ++j) s += nn_length[j];
    p.local_size[i] = s / deg;
  }

  return g;
}

// BFS layer of every node from the fixed nodes (0) along element edges; -1 when unreached.
std::vector<int32_t> Layers(const FacePatch& patch, const EdgeGraph& g) {
  const int32_t nv = static_cast<int32_t>(patch.uv.size());
  const std::vector<int32_t>& nn_offset = g.nn_offset;
  const std::vector<int32_t>& nn = g.nn;
  std::vector<int32_t> layer(nv, -1);
  std::vector<int32_t> queue;
  queue.reserve(nv);
  for (int32_t i = 0; i < nv; ++i) {
    if (patch.fixed[i]) {
      layer[i] = 0;
      queue.push_back(i);
    }
  }
  for (size_t q = 0; q < queue.size(); ++q) {
    const int32_t i = queue[q];
    for (int32_t j = nn_offset[i]; j < nn_offset[i + 1]; ++j) {
      if (layer[nn[j]] < 0) {
        layer[nn[j]] = layer[i] + 1;
        queue.push_back(nn[j]);
      }
    }
  }
  return layer;
}

// Dijkstra along element edges in uv from all fixed nodes, up to `limit` (beyond: infinity
// or a partial distance above it).
std::vector<double> Distances(const FacePatch& patch, const EdgeGraph& g, double limit) {
  const int32_t nv = static_cast<int32_t>(patch.uv.size());
  const std::vector<int32_t>& nn_offset = g.nn_offset;
  const std::vector<int32_t>& nn = g.nn;
  const std::vector<double>& nn_length = g.nn_length;
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (int32_t i = 0; i < nv; ++i) {
    if (patch.fixed[i]) {
      dist[i] = 0.0;
      heap.emplace(0.0, i);
    }
  }
  while (!heap.empty()) {
    const auto [d, i] = heap.top();
    heap.pop();
    if (d > dist[i] || d > limit) continue;
    for (int32_t j = nn_offset[i]; j < nn_offset[i + 1]; ++j) {
      const double nd = d + nn_length[j];
      if (nd < dist[nn[j]]) {
        dist[nn[j]] = nd;
        heap.emplace(nd, nn[j]);
      }
    }
  }
  return dist;
}

// Free set: non-fixed nodes within free_layers BFS layers (and free_distance) of fixed nodes.
absl::Status SelectFree(const FacePatch& patch, const FaceSmoothOptions& o, const EdgeGraph& g,
                        Prepared& p) {
  const int32_t nv = static_cast<int32_t>(patch.uv.size());
  p.slot.assign(nv, -1);
  if (o.free_layers == 0) return absl::OkStatus();
  const std::vector<int32_t> layer = Layers(patch, g);
  std::vector<double> dist;
  if (o.free_distance > 0.0) dist = Distances(patch, g, o.free_distance);
  for (int32_t i = 0; i < nv; ++i) {
    if (patch.fixed[i]) continue;
    if (layer[i] < 0) {
      if (o.free_layers < 0 && o.free_distance <= 0.0) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face patch node %d is free but not connected to any fixed node (the smoothing "
            "problem would be singular)",
            i));
      }
      continue;
    }
    if (o.free_layers > 0 && layer[i] > o.free_layers) continue;
    if (o.free_distance > 0.0 && !(dist[i] <= o.free_distance)) continue;
    p.slot[i] = static_cast<int32_t>(p.free.size());
    p.free.push_back(i);
  }
  return absl::OkStatus();
}

// Stencils of the free nodes; the active elements (with a free node).
absl::Status BuildStencils(const FacePatch& patch, Prepared& p) {
  const int32_t ne = static_cast<int32_t>(patch.elements.size());
  ReferenceStencilCache cache;
  p.st_offset.assign(1, 0);
  p.st_center.reserve(p.free.size());
  std::vector<uint8_t> element_active(ne, 0);
  for (const int32_t i : p.free) {
    const std::span<const int32_t> adjacent(p.ne_elements.data() + p.ne_offset[i],
                                            p.ne_offset[i + 1] - p.ne_offset[i]);
    for (int32_t e : adjacent) element_active[e] = 1;
    absl::StatusOr<NodeFan> fan = BuildNodeFan(i, patch.elements, adjacent);
    if (!fan.ok()) return fan.status();
    absl::StatusOr<const ReferenceStencil*> stencil = cache.Get(fan->sizes);
    if (!stencil.ok()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("face patch node %d: %s", i, stencil.status().message()));
    }
    for (size_t m = 0; m < fan->points.size(); ++m) {
      p.st_nodes.push_back(fan->points[m]);
      p.st_weights.push_back((*stencil)->weights[m]);
    }
    p.st_center.push_back((*stencil)->center);
    p.st_offset.push_back(static_cast<int32_t>(p.st_nodes.size()));
  }
  p.topologies = static_cast<int>(cache.size());
  for (int32_t e = 0; e < ne; ++e) {
    if (element_active[e]) p.active_elements.push_back(e);
  }

  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateInput(const FacePatch& patch, const FaceSmoothOptions& o) {
  const size_t nv = patch.uv.size();
  if (patch.fixed.size() != nv) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "face patch has %d uv positions but %d fixed flags", nv, patch.fixed.size()));
  }
  for (size_t i = 0; i < nv; ++i) {
    if (!patch.uv[i].allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("face patch node %d has a non-finite uv position", i));
    }
  }
  for (size_t e = 0; e < patch.elements.size(); ++e) {
    const std::array<int32_t, 4>& el = patch.elements[e];
    const int n = el[3] < 0 ? 3 : 4;
    if (el[3] < -1) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "face patch element %d: 4th node index %d (use -1 for a triangle)", e, el[3]));
    }
    for (int c = 0; c < n; ++c) {
      if (el[c] < 0 || static_cast<size_t>(el[c]) >= nv) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face patch element %d: node index %d out of range [0, %d)", e, el[c], nv));
      }
      for (int d = 0; d < c; ++d) {
        if (el[c] == el[d]) {
          return absl::InvalidArgumentError(
              absl::StrFormat("face patch element %d repeats node %d", e, el[c]));
        }
      }
    }
  }
  if (o.size_field == SizeField::kInput && !patch.input_uv.empty()) {
    if (patch.input_uv.size() != nv) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "face patch has %d uv positions but %d input positions", nv, patch.input_uv.size()));
    }
    for (size_t i = 0; i < nv; ++i) {
      if (!patch.input_uv[i].allFinite()) {
        return absl::InvalidArgumentError(
            absl::StrFormat("face patch node %d has a non-finite input position", i));
      }
    }
  }
  if (o.size_field != SizeField::kUniform && o.size_field != SizeField::kInput) {
    return absl::InvalidArgumentError("face smoothing size_field: unknown value");
  }
  const KnuppWeights& w = o.weights;
  for (double v : {w.length, w.area, w.orthogonality, w.winslow, w.area_orthogonality}) {
    if (!std::isfinite(v) || v < 0.0) {
      return absl::InvalidArgumentError("face smoothing weights must be finite and >= 0");
    }
  }
  if (w.length + w.winslow + w.area_orthogonality <= 0.0) {
    return absl::InvalidArgumentError(
        "face smoothing needs a positive length, winslow or area_orthogonality weight (area "
        "and orthogonality alone are not elliptic)");
  }
  if (!std::isfinite(o.reference_length)) {
    return absl::InvalidArgumentError("face smoothing reference_length must be finite");
  }
  if (o.picard_iterations < 0) {
    return absl::InvalidArgumentError("face smoothing picard_iterations must be >= 0");
  }
  if (!(o.tolerance >= 0.0)) {
    return absl::InvalidArgumentError("face smoothing tolerance must be >= 0");
  }
  const double max_relaxation = o.scheme == FaceSmoothScheme::kGlobalSystem ? 1.0 : 2.0;
  const bool relaxation_ok = o.scheme == FaceSmoothScheme::kGlobalSystem
                                 ? (o.relaxation > 0.0 && o.relaxation <= 1.0)
                                 : (o.relaxation > 0.0 && o.relaxation < 2.0);
  if (!relaxation_ok) {
    return absl::InvalidArgumentError(
        absl::StrFormat("face smoothing relaxation %g outside (0, %g%s", o.relaxation,
                        max_relaxation, o.scheme == FaceSmoothScheme::kGlobalSystem ? "]" : ")"));
  }
  if (o.free_layers < -1) {
    return absl::InvalidArgumentError("face smoothing free_layers must be >= -1");
  }
  if (!(o.free_distance >= 0.0) || !std::isfinite(o.free_distance)) {
    return absl::InvalidArgumentError("face smoothing free_distance must be finite and >= 0");
  }
  if (o.max_step_halvings < 0 || o.max_step_halvings > 60) {
    return absl::InvalidArgumentError("face smoothing max_step_halvings must be in [0, 60]");
  }
  if (o.iterative_max_iterations < 1 || !(o.iterative_tolerance > 0.0)) {
    return absl::InvalidArgumentError(
        "face smoothing iterative solver needs max iterations >= 1 and tolerance > 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<Prepared> Prepare(const FacePatch& patch, const FaceSmoothOptions& o) {
  const int32_t nv = static_cast<int32_t>(patch.uv.size());
  Prepared p;
  BuildNodeElements(patch, p);
  const EdgeGraph g = BuildEdgeGraph(patch, o, p);
  if (absl::Status s = SelectFree(patch, o, g, p); !s.ok()) return s;
  if (!p.free.empty() && !(p.reference_length > 0.0)) {
    return absl::InvalidArgumentError(
        "face patch has zero mean edge length; cannot non-dimensionalise uv");
  }
  if (absl::Status s = BuildStencils(patch, p); !s.ok()) return s;
  // Origin for the non-dimensional coordinates: the bounding-box minimum (keeps them O(1)).
  if (nv > 0) {
    p.origin = patch.uv[0];
    for (const Vec2& q : patch.uv) p.origin = p.origin.cwiseMin(q);
  }
  return p;
}

}  // namespace shellsmooth::face_smoothing
