#include "core/brep/brep_builder.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"

namespace shellsmooth {
namespace {

constexpr int kGmshLine = 1;
constexpr int kGmshTriangle = 2;
constexpr int kGmshQuad = 3;
constexpr int kGmshPoint = 15;

std::string_view DimName(int dim) {
  switch (dim) {
    case 0: return "point";
    case 1: return "curve";
    case 2: return "surface";
    case 3: return "volume";
    default: return "entity";
  }
}

bool Declared(const Topology& topology, int dim, int tag) {
  switch (dim) {
    case 0: return topology.PointIndex(tag) >= 0;
    case 1: return topology.CurveIndex(tag) >= 0;
    case 2: return topology.SurfaceIndex(tag) >= 0;
    case 3:
      return std::any_of(topology.volumes.begin(), topology.volumes.end(),
                         [tag](const VolumeEntity& v) { return v.tag == tag; });
    default: return false;
  }
}

// Key of the undirected edge {a, b} of point indices.
uint64_t EdgeKey(int32_t a, int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

struct FacetEdge {
  int32_t from = -1;      // first node (directed) of the first facet using the edge
  int32_t count = 0;      // number of facets using the edge
  bool on_curve = false;  // a segment of one of the face's bounding curves
};

double PolylineLength(const Brep& brep, const BrepCurve& curve) {
  double length = 0.0;
  for (size_t i = 1; i < curve.polyline.size(); ++i) {
    length += (brep.points[curve.polyline[i]] - brep.points[curve.polyline[i - 1]]).norm();
  }
  return length;
}

// Node tag -> point index: a dense table when the tags are compact (gmsh numbers nodes
// 1..N), else a hash map. Lookups dominate the build time of large geometries.
class TagIndex {
 public:
  void Reserve(const std::vector<MshNodeBlock>& blocks) {
    size_t total = 0;
    int64_t lo = 0, hi = 0;
    for (const MshNodeBlock& block : blocks) {
      for (int64_t tag : block.tags) {
        lo = total == 0 ? tag : std::min(lo, tag);
        hi = total == 0 ? tag : std::max(hi, tag);
        ++total;
      }
    }
    dense_ = total > 0 && lo >= 0 && hi <= 4 * static_cast<int64_t>(total) + 1024;
    if (dense_) {
      table_.assign(static_cast<size_t>(hi) + 1, -1);
    } else {
      map_.reserve(total);
    }
  }
  // Index of `tag`, inserting `index` when absent; second = inserted.
  std::pair<int32_t, bool> Insert(int64_t tag, int32_t index) {
    if (dense_) {
      int32_t& slot = table_[static_cast<size_t>(tag)];
      if (slot >= 0) return {slot, false};
      slot = index;
      return {index, true};
    }
    auto [it, inserted] = map_.emplace(tag, index);
    return {it->second, inserted};
  }
  int32_t Find(int64_t tag) const {
    if (dense_) {
      return tag >= 0 && tag < static_cast<int64_t>(table_.size())
                 ? table_[static_cast<size_t>(tag)]
                 : -1;
    }
    auto it = map_.find(tag);
    return it == map_.end() ? -1 : it->second;
  }

 private:
  bool dense_ = false;
  std::vector<int32_t> table_;
  absl::flat_hash_map<int64_t, int32_t> map_;
};

class BrepBuilder {
 public:
  BrepBuilder(const MshDocument& doc, std::string_view source) : doc_(doc), source_(source) {}

  absl::StatusOr<Brep> Build() {
    brep_.topology = doc_.entities;
    EntityRef duplicate;
    if (!brep_.topology.BuildIndex(&duplicate)) {
      return Error(absl::StrFormat("%s %d is declared twice in $Entities",
                                   DimName(static_cast<int>(duplicate.dim)), duplicate.tag));
    }
    RETURN_IF_ERROR(ReadNodes());
    RETURN_IF_ERROR(ReadElements());
    RETURN_IF_ERROR(BuildVertices());
    RETURN_IF_ERROR(BuildCurves());
    RETURN_IF_ERROR(BuildFaces());
    ClassifyCurves();
    return std::move(brep_);
  }

 private:
  absl::Status Error(std::string_view what) const {
    return absl::InvalidArgumentError(absl::StrFormat("%s: %s", source_, what));
  }

  absl::Status CheckEntity(int dim, int tag, std::string_view block_kind) const {
    if (!Declared(brep_.topology, dim, tag)) {
      return Error(absl::StrFormat("%s block on %s %d, which is not declared in $Entities",
                                   block_kind, DimName(dim), tag));
    }
    return absl::OkStatus();
  }

  absl::Status ReadNodes() {
    size_t total = 0;
    for (const MshNodeBlock& block : doc_.node_blocks) total += block.tags.size();
    node_index_.Reserve(doc_.node_blocks);
    brep_.points.reserve(total);
    brep_.point_tags.reserve(total);
    for (const MshNodeBlock& block : doc_.node_blocks) {
      RETURN_IF_ERROR(CheckEntity(block.entity_dim, block.entity_tag, "node"));
      if (block.xyz.size() != block.tags.size()) {
        return Error(absl::StrFormat("node block on %s %d has %d tags but %d coordinates",
                                     DimName(block.entity_dim), block.entity_tag,
                                     block.tags.size(), block.xyz.size()));
      }
      for (size_t i = 0; i < block.tags.size(); ++i) {
        const int64_t tag = block.tags[i];
        const Vec3& xyz = block.xyz[i];
        if (!xyz.allFinite()) {
          return Error(absl::StrFormat("node %d on %s %d has non-finite coordinates (%g, %g, %g)",
                                       tag, DimName(block.entity_dim), block.entity_tag, xyz.x(),
                                       xyz.y(), xyz.z()));
        }
        const auto [index, inserted] =
            node_index_.Insert(tag, static_cast<int32_t>(brep_.points.size()));
        if (inserted) {
          brep_.point_tags.push_back(tag);
          brep_.points.push_back(xyz);
        } else if (brep_.points[index] != xyz) {
          const Vec3& old = brep_.points[index];
          return Error(absl::StrFormat(
              "node %d is defined twice with different coordinates ((%.17g, %.17g, %.17g) and "
              "(%.17g, %.17g, %.17g), the second on %s %d)",
              tag, old.x(), old.y(), old.z(), xyz.x(), xyz.y(), xyz.z(),
              DimName(block.entity_dim), block.entity_tag));
        }
        if (block.entity_dim == 0) vertex_block_node_.emplace(block.entity_tag, index);
      }
    }
    return absl::OkStatus();
  }

  absl::StatusOr<int32_t> Node(int64_t tag, int64_t element_tag, const MshElementBlock& block) {
    const int32_t index = node_index_.Find(tag);
    if (index < 0) {
      return Error(absl::StrFormat("element %d on %s %d references undefined node %d",
                                   element_tag, DimName(block.entity_dim), block.entity_tag,
                                   tag));
    }
    return index;
  }

  absl::Status ReadElements() {
    for (const MshElementBlock& block : doc_.element_blocks) {
      RETURN_IF_ERROR(CheckEntity(block.entity_dim, block.entity_tag, "element"));
      // An empty block of any type carries nothing.
      if (block.tags.empty() && block.node_tags.empty()) continue;
      const int type = block.element_type;
      const int64_t first_tag = block.tags.empty() ? 0 : block.tags.front();
      int expected_dim = -1, npe = 0;
      switch (type) {
        case kGmshPoint: expected_dim = 0; npe = 1; break;
        case kGmshLine: expected_dim = 1; npe = 2; break;
        case kGmshTriangle: expected_dim = 2; npe = 3; break;
        case kGmshQuad:
          return Error(absl::StrFormat(
              "element %d on surface %d is a 4-node quadrangle; geometry facets must be "
              "3-node triangles",
              first_tag, block.entity_tag));
        default:
          return Error(absl::StrFormat(
              "element %d on %s %d has gmsh type %d (%s); a geometry file holds only points "
              "(type 15), 2-node lines (type 1) and 3-node triangles (type 2)",
              first_tag, DimName(block.entity_dim), block.entity_tag, type,
              GmshElementTypeName(type)));
      }
      if (block.entity_dim != expected_dim) {
        return Error(absl::StrFormat("element %d (%s) is on %s %d; it must be on a %s",
                                     first_tag, GmshElementTypeName(type),
                                     DimName(block.entity_dim), block.entity_tag,
                                     DimName(expected_dim)));
      }
      if (block.nodes_per_element != npe ||
          block.node_tags.size() != block.tags.size() * static_cast<size_t>(npe)) {
        return Error(absl::StrFormat(
            "element block of type %d on %s %d has %d node tags for %d elements (%d nodes "
            "each expected)",
            type, DimName(block.entity_dim), block.entity_tag, block.node_tags.size(),
            block.tags.size(), npe));
      }
      std::vector<std::array<int32_t, 2>>* segments =
          type == kGmshLine ? &curve_segments_[block.entity_tag] : nullptr;
      std::vector<std::array<int32_t, 3>>* facets =
          type == kGmshTriangle ? &face_facets_[block.entity_tag] : nullptr;
      std::vector<int64_t>* facet_tags =
          type == kGmshTriangle ? &face_facet_tags_[block.entity_tag] : nullptr;
      if (facets != nullptr) {
        facets->reserve(facets->size() + block.tags.size());
        facet_tags->reserve(facet_tags->size() + block.tags.size());
      }
      for (size_t e = 0; e < block.tags.size(); ++e) {
        std::array<int32_t, 3> nodes{-1, -1, -1};
        for (int k = 0; k < npe; ++k) {
          ASSIGN_OR_RETURN(nodes[k], Node(block.node_tags[e * npe + k], block.tags[e], block));
        }
        for (int k = 0; k < npe; ++k) {
          for (int l = k + 1; l < npe; ++l) {
            if (nodes[k] == nodes[l]) {
              return Error(absl::StrFormat("element %d on %s %d uses node %d twice",
                                           block.tags[e], DimName(block.entity_dim),
                                           block.entity_tag, brep_.point_tags[nodes[k]]));
            }
          }
        }
        switch (type) {
          case kGmshPoint: vertex_element_node_.emplace(block.entity_tag, nodes[0]); break;
          case kGmshLine: segments->push_back({nodes[0], nodes[1]}); break;
          default:
            facets->push_back(nodes);
            facet_tags->push_back(block.tags[e]);
            break;
        }
      }
    }
    return absl::OkStatus();
  }

  absl::Status BuildVertices() {
    const Topology& topo = brep_.topology;
    brep_.vertices.reserve(topo.points.size());
    for (const PointEntity& p : topo.points) {
      BrepVertex v;
      v.tag = p.tag;
      if (auto it = vertex_element_node_.find(p.tag); it != vertex_element_node_.end()) {
        v.point = it->second;
      } else if (auto jt = vertex_block_node_.find(p.tag); jt != vertex_block_node_.end()) {
        v.point = jt->second;
      }
      brep_.vertex_index.emplace(p.tag, static_cast<int>(brep_.vertices.size()));
      brep_.vertices.push_back(v);
    }
    return absl::OkStatus();
  }

  absl::Status BuildCurves() {
    const Topology& topo = brep_.topology;
    brep_.curves.reserve(topo.curves.size());
    for (const CurveEntity& c : topo.curves) {
      BrepCurve curve;
      curve.tag = c.tag;
      for (int bp : c.bounding_points) {
        const int vertex = brep_.VertexIndex(std::abs(bp));
        if (vertex < 0) {
          return Error(absl::StrFormat("curve %d: bounding point %d is not declared in $Entities",
                                       c.tag, std::abs(bp)));
        }
        (bp > 0 ? curve.start_vertex : curve.end_vertex) = vertex;
      }
      curve.closed = curve.start_vertex >= 0 && curve.start_vertex == curve.end_vertex;
      auto it = curve_segments_.find(c.tag);
      if (it == curve_segments_.end() || it->second.empty()) {
        curve.kind = CurveKind::kDegenerate;
      } else {
        const int32_t start =
            curve.start_vertex >= 0 ? brep_.vertices[curve.start_vertex].point : -1;
        const int32_t end = curve.end_vertex >= 0 ? brep_.vertices[curve.end_vertex].point : -1;
        ASSIGN_OR_RETURN(curve.polyline,
                         ChainCurveSegments(it->second, start, end, brep_.point_tags,
                                            absl::StrFormat("%s: curve %d", source_, c.tag)));
        curve.closed = curve.polyline.front() == curve.polyline.back();
      }
      brep_.curve_index.emplace(c.tag, static_cast<int>(brep_.curves.size()));
      brep_.curves.push_back(std::move(curve));
    }
    return absl::OkStatus();
  }

  absl::Status BuildFaces() {
    const Topology& topo = brep_.topology;
    brep_.faces.reserve(topo.surfaces.size());
    for (const SurfaceEntity& s : topo.surfaces) {
      BrepFace face;
      face.tag = s.tag;
      auto it = face_facets_.find(s.tag);
      if (it == face_facets_.end() || it->second.empty()) {
        return Error(absl::StrFormat("surface %d has no facets (3-node triangles)", s.tag));
      }
      face.facets = std::move(it->second);
      const int face_index = static_cast<int>(brep_.faces.size());
      // Distinct bounding curves with their number of uses in this boundary.
      std::vector<std::pair<int, int>> uses;  // (curve index, count)
      std::vector<CurveUse> curve_uses;
      for (int bc : s.bounding_curves) {
        const int curve = brep_.CurveIndex(std::abs(bc));
        if (curve < 0) {
          return Error(absl::StrFormat(
              "surface %d: bounding curve %d is not declared in $Entities", s.tag, std::abs(bc)));
        }
        curve_uses.push_back({curve, bc < 0});
        auto u = std::find_if(uses.begin(), uses.end(),
                              [curve](const auto& x) { return x.first == curve; });
        if (u == uses.end()) {
          uses.emplace_back(curve, 1);
          brep_.curves[curve].faces.push_back(face_index);
        } else {
          ++u->second;
        }
      }
      for (const auto& [curve, count] : uses) {
        if (count > 2) {
          return Error(absl::StrFormat("surface %d: curve %d appears %d times in its boundary",
                                       s.tag, brep_.curves[curve].tag, count));
        }
        if (count == 2) seam_uses_[{curve, face_index}] = true;
        if (count == 2) {
          // A seam is crossed once each way. A closed curve listed twice with one sign (gmsh
          // writes a torus face's two seams unsigned) is that seam: its second use is reversed.
          const BrepCurve& c = brep_.curves[curve];
          std::vector<CurveUse*> both;
          for (CurveUse& use : curve_uses) {
            if (use.curve == curve) both.push_back(&use);
          }
          if (both[0]->reversed == both[1]->reversed && c.start_vertex == c.end_vertex) {
            both[1]->reversed = !both[1]->reversed;
          }
        }
      }
      ASSIGN_OR_RETURN(face.loops, BuildLoops(s.tag, curve_uses));
      RETURN_IF_ERROR(CheckFacets(face, face_facet_tags_[s.tag], uses));
      brep_.face_index.emplace(s.tag, face_index);
      brep_.faces.push_back(std::move(face));
    }
    for (const auto& [tag, facets] : face_facets_) {
      if (!facets.empty() && brep_.FaceIndex(tag) < 0) {
        return Error(absl::StrFormat("facets on surface %d, which is not declared", tag));
      }
    }
    return absl::OkStatus();
  }

  std::string EdgeName(int32_t a, int32_t b) const {
    return absl::StrFormat("(%d, %d)", brep_.point_tags[a], brep_.point_tags[b]);
  }

  // Orientation and conformity of the facets of one face with its bounding curves.
  absl::Status CheckFacets(const BrepFace& face, const std::vector<int64_t>& facet_tags,
                           const std::vector<std::pair<int, int>>& uses) const {
    absl::flat_hash_map<uint64_t, FacetEdge> edges;
    edges.reserve(face.facets.size() * 2);
    for (size_t f = 0; f < face.facets.size(); ++f) {
      const auto& t = face.facets[f];
      for (int k = 0; k < 3; ++k) {
        const int32_t a = t[k], b = t[(k + 1) % 3];
        FacetEdge& e = edges[EdgeKey(a, b)];
        if (e.count == 0) {
          e.from = a;
        } else if (e.count == 1 && e.from == a) {
          return Error(absl::StrFormat(
              "surface %d: facets are not consistently oriented: edge %s is used twice in the "
              "same direction (the second time by element %d)",
              face.tag, EdgeName(a, b), facet_tags[f]));
        } else if (e.count >= 2) {
          return Error(absl::StrFormat(
              "surface %d: facet edge %s is used by more than two facets (element %d is the "
              "third)",
              face.tag, EdgeName(a, b), facet_tags[f]));
        }
        ++e.count;
      }
    }
    for (const auto& [curve_index, count] : uses) {
      const BrepCurve& curve = brep_.curves[curve_index];
      for (size_t i = 1; i < curve.polyline.size(); ++i) {
        const int32_t a = curve.polyline[i - 1], b = curve.polyline[i];
        auto it = edges.find(EdgeKey(a, b));
        if (it == edges.end()) {
          return Error(absl::StrFormat(
              "surface %d: facets do not conform with bounding curve %d: its segment %s is not "
              "a facet edge",
              face.tag, curve.tag, EdgeName(a, b)));
        }
        if (it->second.count != count) {
          return Error(absl::StrFormat(
              "surface %d: facets do not conform with bounding curve %d: its segment %s is used "
              "by %d facets (expected %d%s)",
              face.tag, curve.tag, EdgeName(a, b), it->second.count, count,
              count == 2 ? ", the curve is a seam" : ""));
        }
        it->second.on_curve = true;
      }
    }
    for (size_t f = 0; f < face.facets.size(); ++f) {
      const auto& t = face.facets[f];
      for (int k = 0; k < 3; ++k) {
        const int32_t a = t[k], b = t[(k + 1) % 3];
        const FacetEdge& e = edges.find(EdgeKey(a, b))->second;
        if (e.count == 1 && !e.on_curve) {
          return Error(absl::StrFormat(
              "surface %d: facets do not conform with its bounding curves: open facet edge %s "
              "of element %d is not a segment of any bounding curve",
              face.tag, EdgeName(a, b), facet_tags[f]));
        }
      }
    }
    return absl::OkStatus();
  }

  // Chains the oriented curve uses of one face into closed loops (directed Euler circuits of
  // the uses over their vertices, one per connected set of uses).
  absl::StatusOr<std::vector<std::vector<CurveUse>>> BuildLoops(
      int surface_tag, const std::vector<CurveUse>& uses) const {
    const int n = static_cast<int>(uses.size());
    std::vector<int64_t> from(n), to(n);
    for (int u = 0; u < n; ++u) {
      const BrepCurve& c = brep_.curves[uses[u].curve];
      // A curve without vertices closes on itself; a missing end vertex gets a private key
      // that nothing else reaches.
      const int64_t key = -2 * (static_cast<int64_t>(uses[u].curve) + 1);
      const int64_t start = c.start_vertex >= 0 ? c.start_vertex : key;
      const int64_t end = c.end_vertex >= 0 ? c.end_vertex : c.start_vertex < 0 ? key : key - 1;
      from[u] = uses[u].reversed ? end : start;
      to[u] = uses[u].reversed ? start : end;
    }
    absl::flat_hash_map<int64_t, int> balance;
    absl::flat_hash_map<int64_t, std::vector<int>> out;
    for (int u = 0; u < n; ++u) {
      ++balance[from[u]];
      --balance[to[u]];
      out[from[u]].push_back(u);
    }
    for (int u = 0; u < n; ++u) {
      for (int64_t v : {from[u], to[u]}) {
        if (balance[v] != 0) {
          const std::string where =
              v >= 0 ? absl::StrFormat("vertex %d", brep_.vertices[v].tag)
                     : absl::StrFormat("an end of curve %d", brep_.curves[uses[u].curve].tag);
          return Error(absl::StrFormat(
              "surface %d: bounding curves do not close into loops at %s (%d more curve uses "
              "%s there than %s)",
              surface_tag, where, std::abs(balance[v]), balance[v] > 0 ? "start" : "end",
              balance[v] > 0 ? "end" : "start"));
        }
      }
    }
    std::vector<bool> used(n, false);
    // Next unused use leaving `v`: preferably the one following `last` in file order, then
    // one of another curve than `last` (a seam's second use comes after the curves between
    // its two sides), then any.
    auto pick = [&](int64_t v, int last) {
      const std::vector<int>& candidates = out[v];
      int other = -1, any = -1;
      for (int u : candidates) {
        if (used[u]) continue;
        if (last >= 0 && u == last + 1) return u;
        if (any < 0) any = u;
        if (other < 0 && (last < 0 || uses[u].curve != uses[last].curve)) other = u;
      }
      return other >= 0 ? other : any;
    };
    std::vector<std::vector<CurveUse>> loops;
    std::vector<double> lengths;
    for (int first = 0; first < n; ++first) {
      if (used[first]) continue;
      // Hierholzer: walk until stuck, back off appending to the circuit.
      std::vector<int> path, circuit;
      int64_t v = from[first];
      int last = -1;
      while (true) {
        const int u = pick(v, last);
        if (u >= 0) {
          used[u] = true;
          path.push_back(u);
          v = to[u];
          last = u;
        } else {
          if (path.empty()) break;
          const int back = path.back();
          path.pop_back();
          circuit.push_back(back);
          v = from[back];
          last = path.empty() ? -1 : path.back();
        }
      }
      std::reverse(circuit.begin(), circuit.end());
      std::vector<CurveUse> loop;
      double length = 0.0;
      for (int u : circuit) {
        loop.push_back(uses[u]);
        length += PolylineLength(brep_, brep_.curves[uses[u].curve]);
      }
      loops.push_back(std::move(loop));
      lengths.push_back(length);
    }
    if (!loops.empty()) {
      const size_t outer = std::max_element(lengths.begin(), lengths.end()) - lengths.begin();
      std::rotate(loops.begin(), loops.begin() + outer, loops.begin() + outer + 1);
    }
    return loops;
  }

  void ClassifyCurves() {
    for (int c = 0; c < static_cast<int>(brep_.curves.size()); ++c) {
      BrepCurve& curve = brep_.curves[c];
      if (curve.polyline.empty()) {
        curve.kind = CurveKind::kDegenerate;
      } else if (curve.faces.empty()) {
        curve.kind = CurveKind::kUnused;
      } else if (curve.faces.size() == 1) {
        curve.kind = seam_uses_.contains({c, curve.faces[0]}) ? CurveKind::kSeam
                                                              : CurveKind::kFree;
      } else if (curve.faces.size() == 2) {
        curve.kind = CurveKind::kManifold;
      } else {
        curve.kind = CurveKind::kNonManifold;
      }
    }
  }

  const MshDocument& doc_;
  std::string_view source_;
  Brep brep_;
  TagIndex node_index_;
  absl::flat_hash_map<int, int32_t> vertex_element_node_, vertex_block_node_;
  absl::flat_hash_map<int, std::vector<std::array<int32_t, 2>>> curve_segments_;
  absl::flat_hash_map<int, std::vector<std::array<int32_t, 3>>> face_facets_;
  absl::flat_hash_map<int, std::vector<int64_t>> face_facet_tags_;
  absl::flat_hash_map<std::pair<int, int>, bool> seam_uses_;  // (curve, face) used twice
};

}  // namespace

absl::StatusOr<std::vector<int32_t>> ChainCurveSegments(
    absl::Span<const std::array<int32_t, 2>> segments, int32_t start, int32_t end,
    absl::Span<const int64_t> tags, std::string_view what) {
  std::vector<int32_t> path;
  if (segments.empty()) return path;
  auto error = [what](std::string_view message) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: %s", what, message));
  };
  // Incident segments per node (at most two for a chain).
  absl::flat_hash_map<int32_t, std::array<int32_t, 2>> incident;
  incident.reserve(segments.size() + 1);
  for (int32_t s = 0; s < static_cast<int32_t>(segments.size()); ++s) {
    const auto& seg = segments[s];
    if (seg[0] == seg[1]) {
      return error(absl::StrFormat("segment from node %d to itself", tags[seg[0]]));
    }
    for (int32_t node : seg) {
      auto [it, inserted] = incident.try_emplace(node, std::array<int32_t, 2>{s, -1});
      if (inserted) continue;
      if (it->second[1] >= 0) {
        return error(absl::StrFormat(
            "its segments do not form one chain: they branch at node %d (used by 3 or more "
            "segments)",
            tags[node]));
      }
      it->second[1] = s;
    }
  }
  std::vector<int32_t> ends;
  for (const auto& seg : segments) {
    for (int32_t node : seg) {
      if (incident[node][1] < 0) ends.push_back(node);
    }
  }
  const bool declared_closed = start >= 0 && start == end;
  int32_t first = -1;
  if (ends.empty()) {
    if (start >= 0 && end >= 0 && start != end) {
      return error(absl::StrFormat(
          "its segments form a closed ring but the curve runs from node %d to node %d",
          tags[start], tags[end]));
    }
    first = start >= 0 ? start : end >= 0 ? end : segments[0][0];
    if (!incident.contains(first)) {
      return error(absl::StrFormat(
          "its segments form a closed ring that does not pass through its point node %d",
          tags[first]));
    }
  } else if (ends.size() == 2) {
    if (declared_closed) {
      return error(absl::StrFormat(
          "the curve is closed (starts and ends at node %d) but its segments form an open "
          "chain from node %d to node %d",
          tags[start], tags[ends[0]], tags[ends[1]]));
    }
    if (start >= 0) {
      if (start != ends[0] && start != ends[1]) {
        return error(absl::StrFormat(
            "its chain runs between nodes %d and %d and does not start on its start point's "
            "node %d",
            tags[ends[0]], tags[ends[1]], tags[start]));
      }
      first = start;
    } else if (end >= 0) {
      first = end == ends[0] ? ends[1] : ends[0];
    } else {
      // No declared points: start where a segment (as stored) starts.
      first = segments[incident[ends[0]][0]][0] == ends[0] ? ends[0] : ends[1];
    }
    const int32_t last = first == ends[0] ? ends[1] : ends[0];
    if (end >= 0 && last != end) {
      return error(absl::StrFormat(
          "its chain runs from node %d to node %d and does not end on its end point's node %d",
          tags[first], tags[last], tags[end]));
    }
  } else {
    int32_t loose = ends[0];
    for (int32_t node : ends) {
      if (node != start && node != end) {
        loose = node;
        break;
      }
    }
    return error(absl::StrFormat(
        "its segments do not form one chain (a gap or several pieces: %d loose ends), e.g. a "
        "loose end at node %d",
        ends.size(), tags[loose]));
  }
  // Walk. The first segment leaves `first`; on a ring prefer the one stored as leaving it.
  const auto& inc = incident[first];
  int32_t seg = inc[0];
  if (inc[1] >= 0 && segments[inc[0]][0] != first && segments[inc[1]][0] == first) seg = inc[1];
  path.reserve(segments.size() + 1);
  path.push_back(first);
  int32_t node = first;
  size_t walked = 0;
  while (seg >= 0 && walked < segments.size()) {
    ++walked;
    node = segments[seg][0] == node ? segments[seg][1] : segments[seg][0];
    path.push_back(node);
    if (node == first) break;
    const auto& next = incident[node];
    seg = next[0] == seg ? next[1] : next[0];
  }
  if (walked != segments.size()) {
    absl::flat_hash_map<int32_t, bool> visited;
    for (int32_t n : path) visited[n] = true;
    for (const auto& s : segments) {
      if (!visited.contains(s[0])) {
        return error(absl::StrFormat(
            "its segments form several pieces: node %d is not connected to the chain from "
            "node %d",
            tags[s[0]], tags[first]));
      }
    }
    return error(absl::StrFormat("its segments form several pieces (chain from node %d)",
                                 tags[first]));
  }
  return path;
}

std::string_view GmshElementTypeName(int element_type) {
  switch (element_type) {
    case 1: return "2-node line";
    case 2: return "3-node triangle";
    case 3: return "4-node quadrangle";
    case 4: return "4-node tetrahedron";
    case 5: return "8-node hexahedron";
    case 6: return "6-node prism";
    case 7: return "5-node pyramid";
    case 8: return "3-node line";
    case 9: return "6-node triangle";
    case 10: return "9-node quadrangle";
    case 11: return "10-node tetrahedron";
    case 12: return "27-node hexahedron";
    case 13: return "18-node prism";
    case 14: return "14-node pyramid";
    case 15: return "1-node point";
    case 16: return "8-node quadrangle";
    case 17: return "20-node hexahedron";
    case 18: return "15-node prism";
    case 19: return "13-node pyramid";
    case 20: return "9-node incomplete triangle";
    case 21: return "10-node triangle";
    case 22: return "12-node incomplete triangle";
    case 23: return "15-node triangle";
    case 24: return "15-node incomplete triangle";
    case 25: return "21-node triangle";
    case 26: return "4-node line";
    case 27: return "5-node line";
    case 28: return "6-node line";
    case 29: return "20-node tetrahedron";
    case 30: return "35-node tetrahedron";
    case 31: return "56-node tetrahedron";
    case 36: return "16-node quadrangle";
    case 37: return "25-node quadrangle";
    case 38: return "36-node quadrangle";
    default: return "unknown type";
  }
}

absl::StatusOr<Brep> BuildBrep(const MshDocument& geometry, std::string_view source_name) {
  return BrepBuilder(geometry, source_name).Build();
}

}  // namespace shellsmooth
