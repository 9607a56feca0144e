#include "tests/bench/mesh_subdivision.h"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_format.h"
#include "core/quality/metrics.h"
#include "core/quality/reference_normals.h"

namespace shellsmooth::bench {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t EdgeKey(int32_t a, int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

// Puts `x` on the entity `on` of `geometry` (closest point of its polyline or facets).
absl::StatusOr<Vec3> OnEntity(const PreparedGeometry& geometry, EntityRef on, const Vec3& x) {
  if (on.dim == EntityDim::kCurve) {
    const int c = geometry.brep.CurveIndex(on.tag);
    const CurveLocator* locator = c < 0 ? nullptr : geometry.index.curve(c);
    if (locator == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrFormat("curve tag %d is not a curve of the geometry", on.tag));
    }
    return locator->Closest(x).point;
  }
  if (on.dim == EntityDim::kFace) {
    const int f = geometry.brep.FaceIndex(on.tag);
    const FaceLocator* locator = f < 0 ? nullptr : geometry.index.face(f);
    if (locator == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrFormat("face tag %d is not a face of the geometry", on.tag));
    }
    return locator->Closest(x).point;
  }
  return x;
}

}  // namespace

absl::StatusOr<ShellMesh> SubdivideMesh(const ShellMesh& mesh, const PreparedGeometry& geometry) {
  ShellMesh out;
  out.topology = mesh.topology;
  out.node_tags = mesh.node_tags;
  out.xyz = mesh.xyz;
  out.classification = mesh.classification;
  out.points = mesh.points;
  int64_t next_node_tag = 1, next_element_tag = 1;
  for (int64_t t : mesh.node_tags) next_node_tag = std::max(next_node_tag, t + 1);
  for (int64_t t : mesh.element_tags) next_element_tag = std::max(next_element_tag, t + 1);
  for (const MeshLine& l : mesh.lines) next_element_tag = std::max(next_element_tag, l.tag + 1);
  for (const MeshPoint& p : mesh.points) next_element_tag = std::max(next_element_tag, p.tag + 1);

  auto add_node = [&](const Vec3& x, EntityRef on) -> absl::StatusOr<int32_t> {
    absl::StatusOr<Vec3> placed = OnEntity(geometry, on, x);
    if (!placed.ok()) return placed.status();
    out.node_tags.push_back(next_node_tag++);
    out.xyz.push_back(*placed);
    out.classification.push_back(on);
    return static_cast<int32_t>(out.xyz.size() - 1);
  };

  // Curve edges first: the midpoint of a mesh line lies on its curve.
  absl::flat_hash_map<uint64_t, int32_t> midpoint;
  midpoint.reserve(mesh.element_nodes.size() * 2 + mesh.lines.size());
  for (const MeshLine& l : mesh.lines) {
    const uint64_t key = EdgeKey(l.nodes[0], l.nodes[1]);
    int32_t m = -1;
    if (auto it = midpoint.find(key); it != midpoint.end()) {
      m = it->second;
    } else {
      absl::StatusOr<int32_t> added = add_node(0.5 * (mesh.xyz[l.nodes[0]] + mesh.xyz[l.nodes[1]]),
                                               EntityRef{EntityDim::kCurve, l.curve_tag});
      if (!added.ok()) {
        return absl::InvalidArgumentError(
            absl::StrFormat("mesh line %d: %s", l.tag, added.status().message()));
      }
      m = *added;
      midpoint.emplace(key, m);
    }
    out.lines.push_back({l.tag, l.curve_tag, {l.nodes[0], m}});
    out.lines.push_back({next_element_tag++, l.curve_tag, {m, l.nodes[1]}});
  }

  out.element_tags.reserve(mesh.element_tags.size() * 4);
  out.element_nodes.reserve(mesh.element_nodes.size() * 4);
  out.element_face.reserve(mesh.element_face.size() * 4);
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const auto& n = mesh.element_nodes[e];
    const int corners = mesh.NumCorners(e);
    const EntityRef face{EntityDim::kFace, mesh.element_face[e]};
    std::array<int32_t, 4> mid{-1, -1, -1, -1};  // mid[k]: on edge k → k+1
    for (int k = 0; k < corners; ++k) {
      const int32_t a = n[k], b = n[(k + 1) % corners];
      const uint64_t key = EdgeKey(a, b);
      if (auto it = midpoint.find(key); it != midpoint.end()) {
        mid[k] = it->second;
        continue;
      }
      absl::StatusOr<int32_t> added = add_node(0.5 * (mesh.xyz[a] + mesh.xyz[b]), face);
      if (!added.ok()) {
        return absl::InvalidArgumentError(
            absl::StrFormat("element %d: %s", mesh.element_tags[e], added.status().message()));
      }
      mid[k] = *added;
      midpoint.emplace(key, *added);
    }
    std::vector<std::array<int32_t, 4>> children;
    if (corners == 4) {
      Vec3 centre = Vec3::Zero();
      for (int k = 0; k < 4; ++k) centre += 0.25 * mesh.xyz[n[k]];
      absl::StatusOr<int32_t> c = add_node(centre, face);
      if (!c.ok()) return c.status();
      children = {{n[0], mid[0], *c, mid[3]},
                  {mid[0], n[1], mid[1], *c},
                  {*c, mid[1], n[2], mid[2]},
                  {mid[3], *c, mid[2], n[3]}};
    } else {
      children = {{n[0], mid[0], mid[2], -1},
                  {mid[0], n[1], mid[1], -1},
                  {mid[2], mid[1], n[2], -1},
                  {mid[0], mid[1], mid[2], -1}};
    }
    for (size_t i = 0; i < children.size(); ++i) {
      out.element_tags.push_back(i == 0 ? mesh.element_tags[e] : next_element_tag++);
      out.element_nodes.push_back(children[i]);
      out.element_face.push_back(mesh.element_face[e]);
    }
  }

  // Chains: every segment gets its midpoint.
  for (const CurveNodeChain& chain : mesh.curve_chains) {
    CurveNodeChain c;
    c.curve_tag = chain.curve_tag;
    c.closed = chain.closed;
    for (size_t i = 0; i + 1 < chain.nodes.size(); ++i) {
      c.nodes.push_back(chain.nodes[i]);
      auto it = midpoint.find(EdgeKey(chain.nodes[i], chain.nodes[i + 1]));
      if (it == midpoint.end()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "curve %d: chain nodes %d and %d are not joined by a mesh line", chain.curve_tag,
            mesh.node_tags[chain.nodes[i]], mesh.node_tags[chain.nodes[i + 1]]));
      }
      c.nodes.push_back(it->second);
    }
    if (!chain.nodes.empty()) c.nodes.push_back(chain.nodes.back());
    out.curve_chains.push_back(std::move(c));
  }
  int64_t duplicate = 0;
  if (!out.BuildNodeIndex(&duplicate)) {
    return absl::InternalError(absl::StrFormat("duplicate node tag %d", duplicate));
  }
  return out;
}

absl::StatusOr<int64_t> DisplaceMesh(ShellMesh& mesh, const PreparedGeometry& geometry,
                                     double fraction, uint64_t seed) {
  // Inverted as the quality report counts it: reference normals of the mesh as it is (they
  // depend on where the elements lie).
  std::vector<Vec3> normals;
  auto update_normals = [&]() -> absl::Status {
    absl::StatusOr<std::vector<Vec3>> n = quality::ComputeReferenceNormals(mesh, geometry.brep);
    if (!n.ok()) return n.status();
    normals = *std::move(n);
    return absl::OkStatus();
  };
  auto inverted = [&](int32_t e) {
    std::array<Vec3, 4> c;
    const int nc = mesh.NumCorners(e);
    for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
    return quality::IsInverted(quality::Corners(c.data(), static_cast<size_t>(nc)), normals[e]);
  };
  if (absl::Status s = update_normals(); !s.ok()) return s;
  std::vector<bool> was_inverted(mesh.element_nodes.size());
  for (int32_t e = 0; e < mesh.NumElements(); ++e) was_inverted[e] = inverted(e);

  // Candidate targets: face nodes towards an element-edge neighbour, curve nodes towards a
  // chain neighbour (so that they move along their curve).
  const int32_t num_nodes = mesh.NumNodes();
  std::vector<std::vector<int32_t>> towards(num_nodes);
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const auto& n = mesh.element_nodes[e];
    const int corners = mesh.NumCorners(e);
    for (int k = 0; k < corners; ++k) {
      if (mesh.classification[n[k]].dim == EntityDim::kFace) {
        towards[n[k]].push_back(n[(k + 1) % corners]);
        towards[n[k]].push_back(n[(k + corners - 1) % corners]);
      }
    }
  }
  for (const CurveNodeChain& chain : mesh.curve_chains) {
    for (size_t i = 1; i + 1 < chain.nodes.size(); ++i) {
      towards[chain.nodes[i]] = {chain.nodes[i - 1], chain.nodes[i + 1]};
    }
  }
  const std::vector<Vec3> original = mesh.xyz;
  std::vector<bool> moved(num_nodes, false);
  int64_t count = 0;
  for (int32_t v = 0; v < num_nodes; ++v) {
    const EntityDim dim = mesh.classification[v].dim;
    if ((dim != EntityDim::kFace && dim != EntityDim::kCurve) || towards[v].empty()) continue;
    const uint64_t h = SplitMix64(static_cast<uint64_t>(mesh.node_tags[v]) ^ seed);
    const int32_t target = towards[v][h % towards[v].size()];
    const Vec3 x = original[v] + fraction * (original[target] - original[v]);
    absl::StatusOr<Vec3> placed = OnEntity(geometry, mesh.classification[v], x);
    if (!placed.ok()) return placed.status();
    mesh.xyz[v] = *placed;
    moved[v] = true;
    ++count;
  }
  // Undo the moves around newly inverted elements until none is left.
  for (bool changed = true; changed;) {
    changed = false;
    if (absl::Status s = update_normals(); !s.ok()) return s;
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      if (was_inverted[e] || !inverted(e)) continue;
      for (int k = 0; k < mesh.NumCorners(e); ++k) {
        const int32_t v = mesh.element_nodes[e][k];
        if (!moved[v]) continue;
        mesh.xyz[v] = original[v];
        moved[v] = false;
        --count;
        changed = true;
      }
    }
  }
  return count;
}

}  // namespace shellsmooth::bench
