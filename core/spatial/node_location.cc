#include "core/spatial/node_location.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace shellsmooth {
namespace {

// Per-node outcome, turned into a message after the (parallel) location pass.
enum class Outcome : uint8_t {
  kOk,
  kUnclassified,
  kNonFinite,
  kUnknownEntity,
  kNoGeometry,  // degenerate curve / face without facets
  kTooFar,
};

absl::Status CheckMesh(const ShellMesh& mesh, const Brep& brep, const GeometryIndex& index) {
  const size_t n = mesh.xyz.size();
  if (mesh.node_tags.size() != n || mesh.classification.size() != n) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "mesh has %d node coordinates but %d node tags and %d classifications", n,
        mesh.node_tags.size(), mesh.classification.size()));
  }
  if (mesh.element_tags.size() != mesh.element_nodes.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("mesh has %d elements but %d element tags", mesh.element_nodes.size(),
                        mesh.element_tags.size()));
  }
  const int64_t num_nodes = static_cast<int64_t>(n);
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const auto& nodes = mesh.element_nodes[e];
    for (int i = 0; i < mesh.NumCorners(e); ++i) {
      if (nodes[i] < 0 || nodes[i] >= num_nodes) {
        return absl::InvalidArgumentError(
            absl::StrFormat("mesh element %d: corner %d refers to node index %d, outside [0, %d)",
                            mesh.element_tags[e], i, nodes[i], num_nodes));
      }
    }
  }
  for (const MeshLine& line : mesh.lines) {
    for (int i = 0; i < 2; ++i) {
      if (line.nodes[i] < 0 || line.nodes[i] >= num_nodes) {
        return absl::InvalidArgumentError(
            absl::StrFormat("mesh line %d: node %d refers to node index %d, outside [0, %d)",
                            line.tag, i, line.nodes[i], num_nodes));
      }
    }
  }
  if (index.NumCurves() != static_cast<int>(brep.curves.size()) ||
      index.NumFaces() != static_cast<int>(brep.faces.size())) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "geometry index (%d curves, %d faces) was not built from this geometry (%d curves, %d "
        "faces)",
        index.NumCurves(), index.NumFaces(), brep.curves.size(), brep.faces.size()));
  }
  return absl::OkStatus();
}

}  // namespace

NodeTolerances LocateTolerances(const ShellMesh& mesh, double diagonal,
                                const LocateOptions& options) {
  const int32_t n = mesh.NumNodes();
  std::vector<double> shortest(n, std::numeric_limits<double>::infinity());
  double sum = 0.0;
  int64_t count = 0;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const auto& nodes = mesh.element_nodes[e];
    const int corners = mesh.NumCorners(e);
    double element_min = std::numeric_limits<double>::infinity();
    for (int i = 0; i < corners; ++i) {
      const double len = (mesh.xyz[nodes[i]] - mesh.xyz[nodes[(i + 1) % corners]]).norm();
      if (!std::isfinite(len)) continue;
      element_min = std::min(element_min, len);
      sum += len;
      ++count;
    }
    for (int i = 0; i < corners; ++i) shortest[nodes[i]] = std::min(shortest[nodes[i]], element_min);
  }
  // Nodes in no shell element take the edges of their mesh lines.
  std::vector<double> from_lines(n, std::numeric_limits<double>::infinity());
  for (const MeshLine& line : mesh.lines) {
    const int32_t a = line.nodes[0], b = line.nodes[1];
    const double len = (mesh.xyz[a] - mesh.xyz[b]).norm();
    if (!std::isfinite(len)) continue;
    from_lines[a] = std::min(from_lines[a], len);
    from_lines[b] = std::min(from_lines[b], len);
  }
  for (int32_t i = 0; i < n; ++i) {
    if (std::isinf(shortest[i])) shortest[i] = from_lines[i];
  }
  const double mean_edge = count > 0 ? sum / static_cast<double>(count) : 0.0;
  const double fallback = mean_edge > 0.0 ? mean_edge : diagonal;
  const double floor = options.diagonal_floor * diagonal;
  NodeTolerances out;
  out.size.resize(n);
  out.tolerance.resize(n);
  for (int32_t i = 0; i < n; ++i) {
    out.size[i] = std::isfinite(shortest[i]) ? shortest[i] : fallback;
    out.tolerance[i] = std::max(options.relative_tolerance * out.size[i], floor);
  }
  return out;
}

absl::StatusOr<std::vector<NodeLocation>> LocateMeshNodes(const ShellMesh& mesh,
                                                          const Brep& brep,
                                                          const GeometryIndex& index,
                                                          const LocateOptions& options) {
  if (absl::Status s = CheckMesh(mesh, brep, index); !s.ok()) return s;
  const int32_t n = mesh.NumNodes();
  const NodeTolerances tolerances = LocateTolerances(mesh, brep.Diagonal(), options);
  const std::vector<double>& sizes = tolerances.size;

  std::vector<NodeLocation> locations(n);
  std::vector<Outcome> outcomes(n, Outcome::kOk);

  const auto locate = [&](int32_t i) {
    NodeLocation& loc = locations[i];
    const EntityRef ref = mesh.classification[i];
    const Vec3& x = mesh.xyz[i];
    loc.dim = ref.dim;
    if (!x.allFinite()) {
      outcomes[i] = Outcome::kNonFinite;
      return;
    }
    switch (ref.dim) {
      case EntityDim::kNone:
        outcomes[i] = Outcome::kUnclassified;
        return;
      case EntityDim::kVertex: {
        const int v = brep.VertexIndex(ref.tag);
        if (v < 0) {
          outcomes[i] = Outcome::kUnknownEntity;
          return;
        }
        const int32_t p = brep.vertices[v].point;
        if (p < 0 || p >= static_cast<int32_t>(brep.points.size())) {
          outcomes[i] = Outcome::kNoGeometry;
          return;
        }
        loc.entity = v;
        loc.distance = (x - brep.points[p]).norm();
        break;
      }
      case EntityDim::kCurve: {
        const int c = brep.CurveIndex(ref.tag);
        if (c < 0) {
          outcomes[i] = Outcome::kUnknownEntity;
          return;
        }
        loc.entity = c;
        const CurveLocator* curve = index.curve(c);
        if (curve == nullptr) {
          outcomes[i] = Outcome::kNoGeometry;
          return;
        }
        const CurvePoint cp = curve->Closest(x);
        loc.segment = cp.segment;
        loc.tau = cp.tau;
        loc.distance = cp.distance;
        break;
      }
      case EntityDim::kFace: {
        const int f = brep.FaceIndex(ref.tag);
        if (f < 0) {
          outcomes[i] = Outcome::kUnknownEntity;
          return;
        }
        loc.entity = f;
        const FaceLocator* face = index.face(f);
        if (face == nullptr) {
          outcomes[i] = Outcome::kNoGeometry;
          return;
        }
        const FacePoint fp = face->Closest(x);
        loc.facet = fp.facet;
        loc.bary = fp.bary;
        loc.distance = fp.distance;
        break;
      }
    }
    if (!(loc.distance <= tolerances.tolerance[i])) outcomes[i] = Outcome::kTooFar;
  };

  if (options.parallel) {
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, n, 256),
                      [&](const tbb::blocked_range<int32_t>& r) {
                        for (int32_t i = r.begin(); i != r.end(); ++i) locate(i);
                      });
  } else {
    for (int32_t i = 0; i < n; ++i) locate(i);
  }

  int32_t first_bad = -1;
  int64_t num_bad = 0;
  for (int32_t i = 0; i < n; ++i) {
    if (outcomes[i] == Outcome::kOk) continue;
    if (first_bad < 0) first_bad = i;
    ++num_bad;
  }
  if (first_bad < 0) return locations;

  const int32_t i = first_bad;
  const EntityRef ref = mesh.classification[i];
  const int64_t tag = mesh.node_tags[i];
  std::string message;
  switch (outcomes[i]) {
    case Outcome::kOk:
      break;
    case Outcome::kUnclassified:
      message = absl::StrFormat("mesh node %d is not classified on any geometry entity", tag);
      break;
    case Outcome::kNonFinite:
      message = absl::StrFormat("mesh node %d has non-finite coordinates (%g, %g, %g)", tag,
                                mesh.xyz[i].x(), mesh.xyz[i].y(), mesh.xyz[i].z());
      break;
    case Outcome::kUnknownEntity:
      message = absl::StrFormat("mesh node %d is classified on %s %d, which the geometry lacks",
                                tag, EntityDimName(ref.dim), ref.tag);
      break;
    case Outcome::kNoGeometry:
      message = absl::StrFormat(
          "mesh node %d is classified on %s %d, which has no geometry (%s)", tag,
          EntityDimName(ref.dim), ref.tag,
          ref.dim == EntityDim::kCurve  ? "degenerate curve without polyline"
          : ref.dim == EntityDim::kFace ? "face without facets"
                                        : "vertex without point");
      break;
    case Outcome::kTooFar: {
      const double tolerance = tolerances.tolerance[i];
      message = absl::StrFormat(
          "mesh node %d classified on %s %d lies %g from it (local element size %g, tolerance "
          "%g)",
          tag, EntityDimName(ref.dim), ref.tag, locations[i].distance, sizes[i], tolerance);
      break;
    }
  }
  if (num_bad > 1) {
    absl::StrAppendFormat(&message, "; %d more node(s) fail this check", num_bad - 1);
  }
  return absl::InvalidArgumentError(message);
}

NodeDistanceSummary SummariseNodeDistances(const ShellMesh& mesh, const Brep& brep,
                                           std::span<const NodeLocation> locations) {
  NodeDistanceSummary s;
  const size_t n = std::min(locations.size(), mesh.node_tags.size());
  for (size_t i = 0; i < n; ++i) {
    if (s.worst_node < 0 || locations[i].distance > s.max_distance) {
      s.max_distance = locations[i].distance;
      s.worst_node = static_cast<int32_t>(i);
    }
  }
  if (s.worst_node >= 0) {
    s.worst_node_tag = mesh.node_tags[s.worst_node];
    if (static_cast<size_t>(s.worst_node) < mesh.classification.size()) {
      s.worst_entity = mesh.classification[s.worst_node];
    }
  }
  const double diagonal = brep.Diagonal();
  s.max_distance_rel = diagonal > 0.0 ? s.max_distance / diagonal : 0.0;
  return s;
}

}  // namespace shellsmooth
