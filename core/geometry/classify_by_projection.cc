#include "core/geometry/classify_by_projection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/spatial/aabb_tree.h"

namespace shellsmooth {
namespace {

using Tree = AabbTree<3>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Bounding boxes of the vertices, curves and faces of a B-rep (entity index = primitive).
struct EntityTrees {
  Tree vertices, curves, faces;
};

EntityTrees BuildTrees(const Brep& brep) {
  auto box_of = [&](auto&& indices) {
    Tree::Box b;
    for (int32_t p : indices) b.Extend(brep.points[p]);
    return b;
  };
  std::vector<Tree::Box> v, c, f;
  for (const BrepVertex& vertex : brep.vertices) {
    v.push_back(vertex.point >= 0 ? box_of(std::array<int32_t, 1>{vertex.point}) : Tree::Box{});
  }
  for (const BrepCurve& curve : brep.curves) c.push_back(box_of(curve.polyline));
  for (const BrepFace& face : brep.faces) {
    Tree::Box b;
    for (const auto& t : face.facets) {
      for (int32_t p : t) b.Extend(brep.points[p]);
    }
    f.push_back(b);
  }
  return {Tree(v), Tree(c), Tree(f)};
}

}  // namespace

bool IsUnclassified(const ShellMesh& mesh) {
  return !mesh.classification.empty() &&
         std::all_of(mesh.classification.begin(), mesh.classification.end(),
                     [](const EntityRef& r) { return r.dim == EntityDim::kNone; });
}

absl::StatusOr<ProjectionClassification> ClassifyByProjection(ShellMesh& mesh,
                                                              const PreparedGeometry& geometry,
                                                              const LocateOptions& options) {
  const Brep& brep = geometry.brep;
  const GeometryIndex& index = geometry.index;
  const int32_t n = mesh.NumNodes();
  if (static_cast<int32_t>(mesh.classification.size()) != n ||
      static_cast<int32_t>(mesh.element_face.size()) != mesh.NumElements()) {
    return absl::InvalidArgumentError(
        "classification by projection: mesh arrays of different sizes");
  }
  for (int32_t i = 0; i < n; ++i) {
    if (mesh.classification[i].dim != EntityDim::kNone) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "classification by projection: mesh node %d is already classified on %s %d (only "
          "meshes without any classification are classified by projection)",
          mesh.node_tags[i], EntityDimName(mesh.classification[i].dim),
          mesh.classification[i].tag));
    }
  }
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      const int32_t v = mesh.element_nodes[e][k];
      if (v < 0 || v >= n) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "classification by projection: element %d has a node index out of range",
            mesh.element_tags[e]));
      }
    }
  }

  const EntityTrees trees = BuildTrees(brep);
  const NodeTolerances tolerances = LocateTolerances(mesh, geometry.diagonal, options);

  // Nodes: vertex, else curve, else face, each the nearest within the node's tolerance.
  std::vector<EntityRef> cls(static_cast<size_t>(n));
  std::vector<int32_t> entity(static_cast<size_t>(n), -1);  // index into vertices/curves/faces
  ProjectionClassification out;
  std::vector<int32_t> failed;
  for (int32_t i = 0; i < n; ++i) {
    const Vec3& p = mesh.xyz[i];
    const double t = tolerances.tolerance[i];
    double best = kInf;
    int32_t found = -1;
    // The nearest primitive of `tree` within t of p, by `distance`.
    auto nearest_within = [&](const Tree& tree, auto&& distance) {
      tree.VisitContaining(p, t, [&](int32_t k) {
        const double d = distance(k);
        if (d <= t && d < best) best = d, found = k;
        return false;
      });
    };
    EntityDim dim = EntityDim::kVertex;
    nearest_within(trees.vertices,
                   [&](int32_t k) { return (brep.points[brep.vertices[k].point] - p).norm(); });
    if (found < 0) {
      dim = EntityDim::kCurve;
      nearest_within(trees.curves, [&](int32_t k) {
        const CurveLocator* c = index.curve(k);
        return c != nullptr ? c->Closest(p).distance : kInf;
      });
    }
    if (found < 0) {
      dim = EntityDim::kFace;
      nearest_within(trees.faces, [&](int32_t k) {
        const FaceLocator* f = index.face(k);
        return f != nullptr ? f->Closest(p).distance : kInf;
      });
    }
    if (found < 0) {
      failed.push_back(i);
      continue;
    }
    entity[i] = found;
    out.max_distance = std::max(out.max_distance, best);
    switch (dim) {
      case EntityDim::kVertex:
        cls[i] = {dim, brep.vertices[found].tag};
        ++out.vertex_nodes;
        break;
      case EntityDim::kCurve:
        cls[i] = {dim, brep.curves[found].tag};
        ++out.curve_nodes;
        break;
      default:
        cls[i] = {dim, brep.faces[found].tag};
        ++out.face_nodes;
        break;
    }
  }
  if (!failed.empty()) {
    const int32_t i = failed.front();
    const Vec3& p = mesh.xyz[i];
    const auto [face, d2] = trees.faces.Closest(p, [&](int32_t k) {
      const FaceLocator* f = index.face(k);
      if (f == nullptr) return kInf;
      const double d = f->Closest(p).distance;
      return d * d;
    });
    const std::string nearest = face >= 0
                                    ? absl::StrFormat("%.6g from the nearest geometry (face %d",
                                                      std::sqrt(d2), brep.faces[face].tag)
                                    : std::string("far from any geometry (no face with facets");
    return absl::InvalidArgumentError(absl::StrFormat(
        "classification by projection: mesh node %d lies %s; local element size %.6g, "
        "tolerance %.6g); %d more node(s) cannot be classified",
        mesh.node_tags[i], nearest, tolerances.size[i], tolerances.tolerance[i],
        failed.size() - 1));
  }

  // Faces that bound each vertex (through the curves that end at it).
  std::vector<std::vector<int32_t>> vertex_faces(brep.vertices.size());
  for (const BrepCurve& c : brep.curves) {
    for (int32_t v : {c.start_vertex, c.end_vertex}) {
      if (v < 0) continue;
      vertex_faces[v].insert(vertex_faces[v].end(), c.faces.begin(), c.faces.end());
    }
  }
  for (auto& f : vertex_faces) {
    std::sort(f.begin(), f.end());
    f.erase(std::unique(f.begin(), f.end()), f.end());
  }
  auto faces_of = [&](int32_t node) -> std::vector<int32_t> {
    switch (cls[node].dim) {
      case EntityDim::kVertex:
        return vertex_faces[entity[node]];
      case EntityDim::kCurve: {
        std::vector<int32_t> f = brep.curves[entity[node]].faces;
        std::sort(f.begin(), f.end());
        return f;
      }
      default:
        return {entity[node]};
    }
  };

  // Element edges → the elements that use them.
  const int32_t ne = mesh.NumElements();
  absl::flat_hash_map<std::pair<int32_t, int32_t>, std::vector<int32_t>> edge_elements;
  for (int32_t e = 0; e < ne; ++e) {
    const int nc = mesh.NumCorners(e);
    for (int k = 0; k < nc; ++k) {
      const int32_t a = mesh.element_nodes[e][k], b = mesh.element_nodes[e][(k + 1) % nc];
      edge_elements[{std::min(a, b), std::max(a, b)}].push_back(e);
    }
  }
  // Curve chains, ordered by arc length, with the vertex nodes at their ends.
  std::vector<int32_t> vertex_node(brep.vertices.size(), -1);
  std::vector<std::vector<std::pair<double, int32_t>>> on_curve(brep.curves.size());
  for (int32_t i = 0; i < n; ++i) {
    if (cls[i].dim == EntityDim::kVertex && vertex_node[entity[i]] < 0) {
      vertex_node[entity[i]] = i;
    } else if (cls[i].dim == EntityDim::kCurve) {
      const CurveLocator* c = index.curve(entity[i]);
      const CurvePoint q = c->Closest(mesh.xyz[i]);
      on_curve[entity[i]].push_back({c->ArcLength(q.segment, q.tau), i});
    }
  }
  std::vector<CurveNodeChain> chains;
  absl::flat_hash_set<std::pair<int32_t, int32_t>> curve_edges;  // consecutive chain nodes
  for (size_t c = 0; c < brep.curves.size(); ++c) {
    if (on_curve[c].empty()) continue;
    const BrepCurve& curve = brep.curves[c];
    std::sort(on_curve[c].begin(), on_curve[c].end());
    CurveNodeChain chain;
    chain.curve_tag = curve.tag;
    const int32_t start = curve.start_vertex >= 0 ? vertex_node[curve.start_vertex] : -1;
    const int32_t end = curve.end_vertex >= 0 ? vertex_node[curve.end_vertex] : -1;
    if (start >= 0) chain.nodes.push_back(start);
    for (const auto& [arc, node] : on_curve[c]) chain.nodes.push_back(node);
    if (curve.closed) {
      chain.nodes.push_back(chain.nodes.front());
      chain.closed = true;
    } else if (end >= 0) {
      chain.nodes.push_back(end);
    }
    for (size_t k = 0; k + 1 < chain.nodes.size(); ++k) {
      const int32_t a = chain.nodes[k], b = chain.nodes[k + 1];
      if (!edge_elements.contains({std::min(a, b), std::max(a, b)})) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "classification by projection: consecutive nodes %d and %d along curve %d are not "
            "joined by an element edge",
            mesh.node_tags[a], mesh.node_tags[b], curve.tag));
      }
    }
    for (size_t q = 0; q + 1 < chain.nodes.size(); ++q) {
      const int32_t a = chain.nodes[q], b = chain.nodes[q + 1];
      curve_edges.insert({std::min(a, b), std::max(a, b)});
    }
    chains.push_back(std::move(chain));
  }

  // Elements: on the face of their face nodes; else on the one face bounding all corners;
  // else (several do, e.g. a triangle whose corners all lie on one crease curve) on the face of
  // a neighbour across an edge that is not a curve segment, propagated until nothing changes;
  // the rest by the distance of the centroid.
  std::vector<int32_t> face_of(static_cast<size_t>(ne), -1);
  std::vector<std::vector<int32_t>> candidates(static_cast<size_t>(ne));
  for (int32_t e = 0; e < ne; ++e) {
    const int nc = mesh.NumCorners(e);
    int32_t on_face = -1;
    for (int k = 0; k < nc; ++k) {
      const int32_t v = mesh.element_nodes[e][k];
      if (cls[v].dim != EntityDim::kFace) continue;
      if (on_face >= 0 && on_face != entity[v]) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "classification by projection: element %d has nodes on faces %d and %d",
            mesh.element_tags[e], brep.faces[on_face].tag, brep.faces[entity[v]].tag));
      }
      on_face = entity[v];
    }
    std::vector<int32_t> both = faces_of(mesh.element_nodes[e][0]);
    for (int k = 1; k < nc; ++k) {
      const std::vector<int32_t> f = faces_of(mesh.element_nodes[e][k]);
      std::vector<int32_t> common;
      std::set_intersection(both.begin(), both.end(), f.begin(), f.end(),
                            std::back_inserter(common));
      both = std::move(common);
    }
    if (on_face >= 0 && !std::binary_search(both.begin(), both.end(), on_face)) both.clear();
    if (both.empty()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "classification by projection: no face of the geometry bounds all corners of "
          "element %d",
          mesh.element_tags[e]));
    }
    if (on_face >= 0) {
      face_of[e] = on_face;
    } else if (both.size() == 1) {
      face_of[e] = both.front();
    }
    candidates[e] = std::move(both);
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (int32_t e = 0; e < ne; ++e) {
      if (face_of[e] >= 0) continue;
      const int nc = mesh.NumCorners(e);
      for (int k = 0; k < nc && face_of[e] < 0; ++k) {
        const int32_t a = mesh.element_nodes[e][k], b = mesh.element_nodes[e][(k + 1) % nc];
        const std::pair<int32_t, int32_t> edge{std::min(a, b), std::max(a, b)};
        if (curve_edges.contains(edge)) continue;  // across a curve lies another face
        for (int32_t other : edge_elements.at(edge)) {
          const int32_t f = face_of[other];
          if (other != e && f >= 0 &&
              std::binary_search(candidates[e].begin(), candidates[e].end(), f)) {
            face_of[e] = f;
            changed = true;
            break;
          }
        }
      }
    }
  }
  std::vector<int> element_face(mesh.element_face.size());
  for (int32_t e = 0; e < ne; ++e) {
    if (face_of[e] < 0) {
      const int nc = mesh.NumCorners(e);
      Vec3 centroid = Vec3::Zero();
      for (int k = 0; k < nc; ++k) centroid += mesh.xyz[mesh.element_nodes[e][k]] / nc;
      double best = kInf;
      for (int32_t f : candidates[e]) {
        const FaceLocator* loc = index.face(f);
        const double d = loc != nullptr ? loc->Closest(centroid).distance : kInf;
        if (face_of[e] < 0 || d < best) best = d, face_of[e] = f;
      }
    }
    element_face[e] = brep.faces[face_of[e]].tag;
  }

  mesh.classification = std::move(cls);
  mesh.element_face = std::move(element_face);
  mesh.curve_chains = std::move(chains);
  if (mesh.topology.empty()) {
    mesh.topology = brep.topology;
  }
  return out;
}

}  // namespace shellsmooth
