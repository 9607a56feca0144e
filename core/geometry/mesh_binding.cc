#include "core/geometry/mesh_binding.h"

#include <algorithm>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"

namespace shellsmooth {
namespace {

// Signed area of a polygon (shoelace), counter-clockwise positive.
double SignedArea(const Vec2* p, int n) {
  double a = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % n];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

}  // namespace

absl::StatusOr<MeshBinding> MeshBinding::Bind(const ShellMesh& mesh,
                                              std::shared_ptr<const PreparedGeometry> geometry,
                                              const LocateOptions& options) {
  MeshBinding b;
  b.geometry_ = std::move(geometry);
  const PreparedGeometry& g = *b.geometry_;
  const Brep& brep = g.brep;
  ASSIGN_OR_RETURN(b.locations_, LocateMeshNodes(mesh, brep, g.index, options));
  b.distances_ = SummariseNodeDistances(mesh, brep, b.locations_);

  const int num_faces = static_cast<int>(brep.faces.size());
  b.patches_.resize(num_faces);
  b.curve_uses_.resize(num_faces);
  for (int f = 0; f < num_faces; ++f) {
    if (!g.params[f]) continue;
    const auto& uses = g.params[f]->curve_uses;
    std::vector<CurveUseIndex>& index = b.curve_uses_[f];
    for (size_t u = 0; u < uses.size(); ++u) {
      auto it = std::find_if(index.begin(), index.end(), [&](const CurveUseIndex& c) {
        return c.curve == uses[u].curve;
      });
      if (it == index.end()) it = index.insert(index.end(), {uses[u].curve, -1, -1});
      // The last use of each side wins, as in FaceParametrization::CurveNode.
      (uses[u].reversed ? it->reversed : it->forward) = static_cast<int32_t>(u);
    }
    std::sort(index.begin(), index.end(),
              [](const CurveUseIndex& a, const CurveUseIndex& c) { return a.curve < c.curve; });
  }
  for (int f = 0; f < num_faces; ++f) b.patches_[f].face = f;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int f = brep.FaceIndex(mesh.element_face[e]);
    if (f < 0 || !g.params[f].has_value()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "mesh element ", mesh.element_tags[e], " lies on face ", mesh.element_face[e],
          f < 0 ? ", which the geometry does not have" : ", which has no facets"));
    }
    b.patches_[f].elements.push_back(e);
  }

  // Vertex nodes: their local vertex (two at a seam end) on every face they touch.
  auto vertex_locals = [&](int32_t node, int f) -> std::array<int32_t, 2> {
    const FaceParametrization& param = *g.params[f];
    const int32_t point = brep.vertices[b.locations_[node].entity].point;
    std::array<int32_t, 2> seam{-1, -1};  // local vertices from a seam curve ending here
    int32_t any = -1;                      // from any other curve ending here
    for (const FaceCurveUse& use : param.curve_uses) {
      const BrepCurve& curve = brep.curves[use.curve];
      if (use.vertices.empty()) continue;
      int32_t local = -1;
      if (curve.polyline.front() == point) local = use.vertices.front();
      else if (curve.polyline.back() == point) local = use.vertices.back();
      if (local < 0) continue;
      if (param.IsSeam(use.curve)) seam[use.reversed ? 1 : 0] = local;
      else if (any < 0) any = local;
    }
    std::array<int32_t, 2> found{-1, -1};
    if (seam[0] >= 0 || seam[1] >= 0) {
      found = {seam[0] >= 0 ? seam[0] : seam[1], seam[1] >= 0 ? seam[1] : seam[0]};
    } else if (any >= 0) {
      found = {any, any};
    }
    if (found[0] < 0) {
      for (int32_t l = 0; l < static_cast<int32_t>(param.points.size()); ++l) {
        if (param.points[l] == point) {
          found = {l, l};
          break;
        }
      }
    }
    return found;
  };

  for (int f = 0; f < num_faces; ++f) {
    FaceMeshPatch& patch = b.patches_[f];
    if (patch.elements.empty()) continue;
    const int face_tag = brep.faces[f].tag;
    // Check classification and collect vertex-node locals first (UvOnFace needs them).
    for (int32_t e : patch.elements) {
      for (int k = 0; k < mesh.NumCorners(e); ++k) {
        const int32_t v = mesh.element_nodes[e][k];
        const NodeLocation& loc = b.locations_[v];
        bool ok = false;
        if (loc.dim == EntityDim::kFace) {
          ok = loc.entity == f;
        } else if (loc.dim == EntityDim::kCurve) {
          const auto& faces = brep.curves[loc.entity].faces;
          ok = std::find(faces.begin(), faces.end(), f) != faces.end();
        } else if (loc.dim == EntityDim::kVertex) {
          const std::array<int32_t, 2> locals = vertex_locals(v, f);
          ok = locals[0] >= 0;
          if (ok) b.vertex_uv_.push_back({v, f, {locals[0], locals[1]}});
        }
        if (!ok) {
          const EntityRef c = mesh.classification[v];
          return absl::InvalidArgumentError(absl::StrCat(
              "mesh element ", mesh.element_tags[e], " on face ", face_tag, " uses node ",
              mesh.node_tags[v], " classified on ", EntityDimName(c.dim), " ", c.tag,
              ", which is neither the face nor on its boundary"));
        }
      }
    }
  }
  std::sort(b.vertex_uv_.begin(), b.vertex_uv_.end(), [](const auto& a, const auto& c) {
    return std::pair(a.node, a.face) < std::pair(c.node, c.face);
  });
  b.vertex_uv_.erase(std::unique(b.vertex_uv_.begin(), b.vertex_uv_.end(),
                                 [](const auto& a, const auto& c) {
                                   return a.node == c.node && a.face == c.face;
                                 }),
                     b.vertex_uv_.end());

  for (int f = 0; f < num_faces; ++f) {
    FaceMeshPatch& patch = b.patches_[f];
    if (patch.elements.empty()) continue;
    absl::flat_hash_map<std::pair<int32_t, uint8_t>, int32_t> patch_index;
    double positive_area = 0.0, negative_area = 0.0;
    std::vector<double> areas;
    for (int32_t e : patch.elements) {
      const int n = mesh.NumCorners(e);
      NodeUv uvs[4];
      Vec2 reference = Vec2::Zero();
      int singles = 0;
      for (int k = 0; k < n; ++k) {
        uvs[k] = b.UvOnFace(mesh.element_nodes[e][k], f);
        if (!uvs[k].two_sided) {
          reference += uvs[k].uv[0];
          ++singles;
        }
      }
      uint8_t side[4] = {0, 0, 0, 0};
      Vec2 chosen[4];
      if (singles > 0) {
        reference /= singles;
        for (int k = 0; k < n; ++k) {
          side[k] = uvs[k].two_sided && (uvs[k].uv[1] - reference).squaredNorm() <
                                            (uvs[k].uv[0] - reference).squaredNorm()
                        ? 1
                        : 0;
          chosen[k] = uvs[k].uv[side[k]];
        }
      } else {
        // Every corner is on the seam: take the side whose polygon has the larger |area|.
        Vec2 p0[4], p1[4];
        for (int k = 0; k < n; ++k) {
          p0[k] = uvs[k].uv[0];
          p1[k] = uvs[k].uv[1];
        }
        const uint8_t s = std::abs(SignedArea(p1, n)) > std::abs(SignedArea(p0, n)) ? 1 : 0;
        for (int k = 0; k < n; ++k) {
          side[k] = s;
          chosen[k] = uvs[k].uv[s];
        }
      }
      std::array<int32_t, 4> corners{-1, -1, -1, -1};
      for (int k = 0; k < n; ++k) {
        const int32_t v = mesh.element_nodes[e][k];
        const uint8_t s = uvs[k].two_sided ? side[k] : 0;
        auto [it, inserted] =
            patch_index.try_emplace({v, s}, static_cast<int32_t>(patch.nodes.size()));
        if (inserted) {
          patch.nodes.push_back({v, s});
          const bool interior = b.locations_[v].dim == EntityDim::kFace;
          patch.fixed.push_back(interior ? 0 : 1);
          patch.interior_nodes += interior ? 1 : 0;
        }
        corners[k] = it->second;
      }
      const double area = SignedArea(chosen, n);
      (area >= 0 ? positive_area : negative_area) += std::abs(area);
      patch.corners.push_back(corners);
    }
    // Orientation of the face's elements in uv: the majority (by area) decides; the mesh's
    // corner order is reversed for the patch when the facets run the other way.
    const bool reverse = negative_area > positive_area;
    patch.reversed.assign(patch.elements.size(), reverse);
    if (reverse) {
      for (auto& c : patch.corners) {
        if (c[3] >= 0) std::swap(c[1], c[3]);
        else std::swap(c[1], c[2]);
      }
    }
  }
  return b;
}

NodeUv MeshBinding::UvOnFace(int32_t node, int32_t face) const {
  const PreparedGeometry& g = *geometry_;
  const FaceParametrization& param = *g.params[face];
  const NodeLocation& loc = locations_[node];
  NodeUv out;
  switch (loc.dim) {
    case EntityDim::kFace: {
      const auto& facet = param.facets[loc.facet];
      out.uv[0] = loc.bary[0] * param.uv[facet[0]] + loc.bary[1] * param.uv[facet[1]] +
                  loc.bary[2] * param.uv[facet[2]];
      out.uv[1] = out.uv[0];
      break;
    }
    case EntityDim::kCurve: {
      // Same result as param.CurveNode(entity, segment / segment + 1), without its scan.
      const std::vector<CurveUseIndex>& index = curve_uses_[face];
      const auto it = std::lower_bound(
          index.begin(), index.end(), loc.entity,
          [](const CurveUseIndex& c, int32_t curve) { return c.curve < curve; });
      if (it == index.end() || it->curve != loc.entity) break;  // Bind() checked the curve
      const int32_t fwd = it->forward >= 0 ? it->forward : it->reversed;
      const int32_t rev = it->reversed >= 0 ? it->reversed : it->forward;
      const auto& vf = param.curve_uses[fwd].vertices;
      const auto& vr = param.curve_uses[rev].vertices;
      const size_t k = static_cast<size_t>(loc.segment);
      if (loc.segment < 0 || k + 1 >= vf.size() || k + 1 >= vr.size()) break;
      out.uv[0] = (1.0 - loc.tau) * param.uv[vf[k]] + loc.tau * param.uv[vf[k + 1]];
      out.uv[1] = (1.0 - loc.tau) * param.uv[vr[k]] + loc.tau * param.uv[vr[k + 1]];
      out.two_sided = vf[k] != vr[k] || vf[k + 1] != vr[k + 1];
      break;
    }
    case EntityDim::kVertex: {
      auto it = std::lower_bound(
          vertex_uv_.begin(), vertex_uv_.end(), std::pair(node, face),
          [](const VertexUvKey& k, const std::pair<int32_t, int32_t>& v) {
            return std::pair(k.node, k.face) < v;
          });
      if (it == vertex_uv_.end() || it->node != node || it->face != face) break;
      out.uv[0] = param.uv[it->local[0]];
      out.uv[1] = param.uv[it->local[1]];
      out.two_sided = it->local[0] != it->local[1];
      break;
    }
    case EntityDim::kNone:
      break;
  }
  return out;
}

Vec3 MeshBinding::PointOf(int32_t node) const {
  const PreparedGeometry& g = *geometry_;
  const NodeLocation& loc = locations_[node];
  switch (loc.dim) {
    case EntityDim::kVertex:
      return g.brep.points[g.brep.vertices[loc.entity].point];
    case EntityDim::kCurve:
      return g.index.curve(loc.entity)->PointAt(loc.segment, loc.tau);
    case EntityDim::kFace: {
      const auto& facet = g.brep.faces[loc.entity].facets[loc.facet];
      return loc.bary[0] * g.brep.points[facet[0]] + loc.bary[1] * g.brep.points[facet[1]] +
             loc.bary[2] * g.brep.points[facet[2]];
    }
    case EntityDim::kNone:
      break;
  }
  return Vec3::Zero();
}

}  // namespace shellsmooth
