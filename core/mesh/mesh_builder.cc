#include "core/mesh/mesh_builder.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_format.h"
#include "core/brep/brep_builder.h"
#include "core/common/status_macros.h"

namespace shellsmooth {
namespace {

constexpr int kGmshLine = 1;
constexpr int kGmshTriangle = 2;
constexpr int kGmshQuad = 3;
constexpr int kGmshPoint = 15;

// Relative tolerance (of the geometry's diagonal) for a mesh node on a vertex.
constexpr double kVertexTolerance = 1e-9;

std::string_view DimName(int dim) {
  switch (dim) {
    case 0: return "point";
    case 1: return "curve";
    case 2: return "surface";
    case 3: return "volume";
    default: return "entity";
  }
}

std::string EntityName(EntityRef ref) {
  if (ref.dim == EntityDim::kNone) return "no entity";
  return absl::StrFormat("%s %d", DimName(static_cast<int>(ref.dim)), ref.tag);
}

class ShellMeshBuilder {
 public:
  ShellMeshBuilder(const MshDocument& doc, std::string_view source) : doc_(doc), source_(source) {}

  absl::StatusOr<ShellMesh> Build() {
    mesh_.topology = doc_.entities;
    EntityRef duplicate;
    if (!mesh_.topology.BuildIndex(&duplicate)) {
      return Error(absl::StrFormat("%s is declared twice in $Entities", EntityName(duplicate)));
    }
    RETURN_IF_ERROR(ReadNodes());
    RETURN_IF_ERROR(ReadElements());
    if (mesh_.element_nodes.empty()) {
      return Error("the mesh has no shell elements (3-node triangles or 4-node quads)");
    }
    RETURN_IF_ERROR(BuildCurveChains());
    return std::move(mesh_);
  }

 private:
  absl::Status Error(std::string_view what) const {
    return absl::InvalidArgumentError(absl::StrFormat("%s: %s", source_, what));
  }

  absl::Status CheckEntity(int dim, int tag, std::string_view block_kind) const {
    const bool declared = dim >= 0 && dim <= 2 &&
                          mesh_.topology.Has({static_cast<EntityDim>(dim), tag});
    if (!declared) {
      if (dim == 3) {
        return Error(absl::StrFormat(
            "%s block on volume %d: only shell meshes (points, curves, surfaces) are supported",
            block_kind, tag));
      }
      return Error(absl::StrFormat("%s block on %s %d, which is not declared in $Entities",
                                   block_kind, DimName(dim), tag));
    }
    return absl::OkStatus();
  }

  absl::Status ReadNodes() {
    size_t total = 0;
    for (const MshNodeBlock& block : doc_.node_blocks) total += block.tags.size();
    mesh_.node_tags.reserve(total);
    mesh_.xyz.reserve(total);
    mesh_.classification.reserve(total);
    mesh_.node_index.reserve(total);
    for (const MshNodeBlock& block : doc_.node_blocks) {
      RETURN_IF_ERROR(CheckEntity(block.entity_dim, block.entity_tag, "node"));
      if (block.xyz.size() != block.tags.size()) {
        return Error(absl::StrFormat("node block on %s %d has %d tags but %d coordinates",
                                     DimName(block.entity_dim), block.entity_tag,
                                     block.tags.size(), block.xyz.size()));
      }
      const EntityRef on{static_cast<EntityDim>(block.entity_dim), block.entity_tag};
      for (size_t i = 0; i < block.tags.size(); ++i) {
        const int64_t tag = block.tags[i];
        const Vec3& xyz = block.xyz[i];
        if (!xyz.allFinite()) {
          return Error(absl::StrFormat("node %d on %s has non-finite coordinates (%g, %g, %g)",
                                       tag, EntityName(on), xyz.x(), xyz.y(), xyz.z()));
        }
        const int32_t index = static_cast<int32_t>(mesh_.node_tags.size());
        if (!mesh_.node_index.emplace(tag, index).second) {
          const EntityRef first = mesh_.classification[mesh_.node_index[tag]];
          return Error(absl::StrFormat("duplicate node tag %d (on %s and on %s)", tag,
                                       EntityName(first), EntityName(on)));
        }
        mesh_.node_tags.push_back(tag);
        mesh_.xyz.push_back(xyz);
        mesh_.classification.push_back(on);
        if (block.entity_dim == 0) vertex_node_.try_emplace(block.entity_tag, index);
      }
    }
    return absl::OkStatus();
  }

  absl::Status ReadElements() {
    absl::flat_hash_set<int64_t> element_tags;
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
        case kGmshQuad: expected_dim = 2; npe = 4; break;
        default:
          return Error(absl::StrFormat(
              "element %d has gmsh type %d (%s); only 3-node triangles and 4-node quads are "
              "supported",
              first_tag, type, GmshElementTypeName(type)));
      }
      if (block.entity_dim != expected_dim) {
        return Error(absl::StrFormat(
            "element %d (%s) is on %s %d; %s must be on a %s", first_tag,
            GmshElementTypeName(type), DimName(block.entity_dim), block.entity_tag,
            expected_dim == 2 ? "shell elements" : expected_dim == 1 ? "lines" : "points",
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
      for (size_t e = 0; e < block.tags.size(); ++e) {
        const int64_t tag = block.tags[e];
        if (!element_tags.insert(tag).second) {
          return Error(absl::StrFormat("duplicate element tag %d (again on %s %d)", tag,
                                       DimName(block.entity_dim), block.entity_tag));
        }
        std::array<int32_t, 4> nodes{-1, -1, -1, -1};
        for (int k = 0; k < npe; ++k) {
          const int64_t node_tag = block.node_tags[e * npe + k];
          nodes[k] = mesh_.NodeIndex(node_tag);
          if (nodes[k] < 0) {
            return Error(absl::StrFormat("element %d on %s %d references undefined node %d",
                                         tag, DimName(block.entity_dim), block.entity_tag,
                                         node_tag));
          }
          for (int l = 0; l < k; ++l) {
            if (nodes[l] == nodes[k]) {
              return Error(absl::StrFormat("element %d on %s %d uses node %d twice", tag,
                                           DimName(block.entity_dim), block.entity_tag,
                                           node_tag));
            }
          }
        }
        switch (type) {
          case kGmshPoint:
            mesh_.points.push_back({tag, block.entity_tag, nodes[0]});
            break;
          case kGmshLine:
            mesh_.lines.push_back({tag, block.entity_tag, {nodes[0], nodes[1]}});
            break;
          default:
            mesh_.element_tags.push_back(tag);
            mesh_.element_nodes.push_back(nodes);
            mesh_.element_face.push_back(block.entity_tag);
            break;
        }
      }
    }
    return absl::OkStatus();
  }

  absl::Status BuildCurveChains() {
    // Point elements name the node on a vertex; node blocks on the vertex are the fallback.
    for (const MeshPoint& p : mesh_.points) vertex_node_.insert_or_assign(p.vertex_tag, p.node);
    absl::flat_hash_map<int, std::vector<std::array<int32_t, 2>>> segments;
    for (const MeshLine& line : mesh_.lines) segments[line.curve_tag].push_back(line.nodes);
    std::vector<bool> on_chain(mesh_.node_tags.size(), false);
    for (const CurveEntity& curve : mesh_.topology.curves) {
      auto it = segments.find(curve.tag);
      if (it == segments.end()) continue;
      int32_t start = -1, end = -1;
      for (int bp : curve.bounding_points) {
        auto v = vertex_node_.find(std::abs(bp));
        const int32_t node = v == vertex_node_.end() ? -1 : v->second;
        (bp > 0 ? start : end) = node;
      }
      CurveNodeChain chain;
      chain.curve_tag = curve.tag;
      ASSIGN_OR_RETURN(chain.nodes,
                       ChainCurveSegments(it->second, start, end, mesh_.node_tags,
                                          absl::StrFormat("%s: curve %d (mesh lines)", source_,
                                                          curve.tag)));
      chain.closed = chain.nodes.front() == chain.nodes.back();
      const EntityRef on{EntityDim::kCurve, curve.tag};
      for (size_t i = 1; i + 1 < chain.nodes.size(); ++i) {
        const int32_t n = chain.nodes[i];
        if (!(mesh_.classification[n] == on)) {
          return Error(absl::StrFormat(
              "curve %d: node %d inside the chain of its lines is classified on %s", curve.tag,
              mesh_.node_tags[n], EntityName(mesh_.classification[n])));
        }
      }
      for (size_t i = 1; i + 1 < chain.nodes.size(); ++i) on_chain[chain.nodes[i]] = true;
      mesh_.curve_chains.push_back(std::move(chain));
    }
    for (int32_t n = 0; n < mesh_.NumNodes(); ++n) {
      if (mesh_.classification[n].dim == EntityDim::kCurve && !on_chain[n]) {
        return Error(absl::StrFormat(
            "node %d is classified on curve %d but is not an interior node of that curve's "
            "chain of lines",
            mesh_.node_tags[n], mesh_.classification[n].tag));
      }
    }
    return absl::OkStatus();
  }

  const MshDocument& doc_;
  std::string_view source_;
  ShellMesh mesh_;
  absl::flat_hash_map<int, int32_t> vertex_node_;  // vertex tag -> node index
};

}  // namespace

absl::StatusOr<ShellMesh> BuildShellMesh(const MshDocument& mesh, std::string_view source_name) {
  return ShellMeshBuilder(mesh, source_name).Build();
}

absl::Status CheckMeshAgainstBrep(const ShellMesh& mesh, const Brep& brep) {
  auto exists = [&brep](EntityRef ref) {
    switch (ref.dim) {
      case EntityDim::kVertex: return brep.VertexIndex(ref.tag) >= 0;
      case EntityDim::kCurve: return brep.CurveIndex(ref.tag) >= 0;
      case EntityDim::kFace: return brep.FaceIndex(ref.tag) >= 0;
      case EntityDim::kNone: return true;
    }
    return false;
  };
  const double tolerance = kVertexTolerance * brep.Diagonal();
  for (int32_t n = 0; n < mesh.NumNodes(); ++n) {
    const EntityRef on = mesh.classification[n];
    if (!exists(on)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "mesh node %d is classified on %s, which the geometry does not have",
          mesh.node_tags[n], EntityName(on)));
    }
    if (on.dim != EntityDim::kVertex) continue;
    const BrepVertex& vertex = brep.vertices[brep.VertexIndex(on.tag)];
    if (vertex.point < 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "mesh node %d is on point %d, which has no node in the geometry", mesh.node_tags[n],
          on.tag));
    }
    const double distance = (mesh.xyz[n] - brep.points[vertex.point]).norm();
    if (!(distance <= tolerance)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "mesh node %d on point %d lies %g from the geometry point (node %d), more than the "
          "tolerance %g (%g x the model diagonal)",
          mesh.node_tags[n], on.tag, distance, brep.point_tags[vertex.point], tolerance,
          kVertexTolerance));
    }
  }
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    if (brep.FaceIndex(mesh.element_face[e]) < 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("mesh element %d is on surface %d, which the geometry does not have",
                          mesh.element_tags[e], mesh.element_face[e]));
    }
  }
  for (const MeshLine& line : mesh.lines) {
    if (brep.CurveIndex(line.curve_tag) < 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("mesh line %d is on curve %d, which the geometry does not have",
                          line.tag, line.curve_tag));
    }
  }
  for (const MeshPoint& point : mesh.points) {
    if (brep.VertexIndex(point.vertex_tag) < 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("mesh point element %d is on point %d, which the geometry does not "
                          "have",
                          point.tag, point.vertex_tag));
    }
  }
  return absl::OkStatus();
}

MshDocument ShellMeshToMsh(const ShellMesh& mesh) {
  MshDocument doc;
  doc.version = 4.1;
  doc.binary = false;
  doc.entities = mesh.topology;

  // Entity of every node; unclassified nodes go to the surface of their first element.
  std::vector<EntityRef> on = mesh.classification;
  on.resize(mesh.xyz.size(), EntityRef{});
  if (std::any_of(on.begin(), on.end(),
                  [](const EntityRef& r) { return r.dim == EntityDim::kNone; })) {
    const int fallback = !mesh.topology.surfaces.empty() ? mesh.topology.surfaces.front().tag
                         : !mesh.element_face.empty()    ? mesh.element_face.front()
                                                         : 0;
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      for (int k = 0; k < mesh.NumCorners(e); ++k) {
        EntityRef& r = on[mesh.element_nodes[e][k]];
        if (r.dim == EntityDim::kNone) r = {EntityDim::kFace, mesh.element_face[e]};
      }
    }
    for (EntityRef& r : on) {
      if (r.dim == EntityDim::kNone) r = {EntityDim::kFace, fallback};
    }
  }

  absl::flat_hash_map<std::pair<int, int>, size_t> node_block;
  for (int32_t n = 0; n < static_cast<int32_t>(on.size()); ++n) {
    const std::pair<int, int> key{static_cast<int>(on[n].dim), on[n].tag};
    auto [it, inserted] = node_block.try_emplace(key, doc.node_blocks.size());
    if (inserted) {
      MshNodeBlock block;
      block.entity_dim = key.first;
      block.entity_tag = key.second;
      doc.node_blocks.push_back(std::move(block));
    }
    MshNodeBlock& block = doc.node_blocks[it->second];
    block.tags.push_back(mesh.node_tags[n]);
    block.xyz.push_back(mesh.xyz[n]);
  }

  // Element blocks keyed by (dim, entity, type), grouped points, lines, shells.
  absl::flat_hash_map<std::tuple<int, int, int>, size_t> element_block;
  auto block_for = [&](int dim, int tag, int type, int npe) -> MshElementBlock& {
    auto [it, inserted] = element_block.try_emplace({dim, tag, type}, doc.element_blocks.size());
    if (inserted) {
      MshElementBlock block;
      block.entity_dim = dim;
      block.entity_tag = tag;
      block.element_type = type;
      block.nodes_per_element = npe;
      doc.element_blocks.push_back(std::move(block));
    }
    return doc.element_blocks[it->second];
  };
  for (const MeshPoint& p : mesh.points) {
    MshElementBlock& block = block_for(0, p.vertex_tag, kGmshPoint, 1);
    block.tags.push_back(p.tag);
    block.node_tags.push_back(mesh.node_tags[p.node]);
  }
  for (const MeshLine& line : mesh.lines) {
    MshElementBlock& block = block_for(1, line.curve_tag, kGmshLine, 2);
    block.tags.push_back(line.tag);
    block.node_tags.push_back(mesh.node_tags[line.nodes[0]]);
    block.node_tags.push_back(mesh.node_tags[line.nodes[1]]);
  }
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int corners = mesh.NumCorners(e);
    MshElementBlock& block = block_for(2, mesh.element_face[e],
                                       corners == 4 ? kGmshQuad : kGmshTriangle, corners);
    block.tags.push_back(mesh.element_tags[e]);
    for (int k = 0; k < corners; ++k) {
      block.node_tags.push_back(mesh.node_tags[mesh.element_nodes[e][k]]);
    }
  }
  return doc;
}

}  // namespace shellsmooth
