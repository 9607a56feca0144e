#include "core/quality/reference_normals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Geometry>

#include "absl/strings/str_format.h"
#include "core/brep/brep.h"
#include "core/common/status_macros.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/mesh_check.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace shellsmooth::quality {
namespace {

// Cells per axis are capped so that keys (ix + nx·(iy + ny·iz)) fit in int64.
constexpr double kMaxCellsPerAxis = 1 << 20;
// A dense cell array is used while it has at most this many cells per facet (else a hash map).
constexpr int64_t kDenseCellsPerFacet = 4;
constexpr int64_t kDenseMinCells = 4096;

Vec3 Normalised(const Vec3& v) {
  const double len = v.norm();
  return len > 0.0 ? Vec3(v / len) : Vec3::Zero();
}

}  // namespace

double PointTriangleDistanceSquared(const Vec3& p, const Vec3& a, const Vec3& b,
                                    const Vec3& c) {
  // Voronoi regions of the vertices, edges and interior (Ericson, Real-Time Collision
  // Detection, §5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return ap.squaredNorm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return (ap - v * ab).squaredNorm();
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return (ap - w * ac).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - w * (c - b)).squaredNorm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) {  // degenerate triangle: the closest of its vertices
    return std::min({ap.squaredNorm(), bp.squaredNorm(), cp.squaredNorm()});
  }
  const double v = vb / denom, w = vc / denom;
  return (ap - v * ab - w * ac).squaredNorm();
}

ElementBall ElementBallOf(Corners p) {
  ElementBall ball;
  if (p.empty()) return ball;
  for (const Vec3& q : p) ball.centre += q;
  ball.centre /= static_cast<double>(p.size());
  for (const Vec3& q : p) ball.radius = std::max(ball.radius, (q - ball.centre).norm());
  return ball;
}

absl::StatusOr<FacetGrid> FacetGrid::Build(const Brep& geometry, int face_index,
                                           double cell_size) {
  if (face_index < 0 || face_index >= static_cast<int>(geometry.faces.size())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("face index %d is out of range (the geometry has %d faces)", face_index,
                        geometry.faces.size()));
  }
  const BrepFace& face = geometry.faces[face_index];
  if (face.facets.empty()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("geometry face %d has no facets", face.tag));
  }
  FacetGrid grid;
  const int32_t n = static_cast<int32_t>(face.facets.size());
  const int64_t num_points = static_cast<int64_t>(geometry.points.size());
  grid.centroid_.resize(n);
  grid.weighted_normal_.resize(n);
  grid.corners_.resize(n);
  double total_area = 0.0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max());
  Vec3 hi = Vec3::Constant(std::numeric_limits<double>::lowest());
  for (int32_t f = 0; f < n; ++f) {
    const std::array<int32_t, 3>& facet = face.facets[f];
    for (int32_t v : facet) {
      if (v < 0 || v >= num_points) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "geometry face %d: facet %d uses point index %d, out of range [0, %d)", face.tag, f,
            v, num_points));
      }
    }
    const Vec3& a = geometry.points[facet[0]];
    const Vec3& b = geometry.points[facet[1]];
    const Vec3& c = geometry.points[facet[2]];
    grid.centroid_[f] = (a + b + c) / 3.0;
    grid.weighted_normal_[f] = (b - a).cross(c - a);
    grid.corners_[f] = {a, b, c};
    if (!grid.centroid_[f].allFinite() || !grid.weighted_normal_[f].allFinite()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "geometry face %d: facet %d has non-finite coordinates", face.tag, f));
    }
    total_area += 0.5 * grid.weighted_normal_[f].norm();
    for (const Vec3& q : {a, b, c}) {
      grid.reach_ = std::max(grid.reach_, (q - grid.centroid_[f]).norm());
    }
    lo = lo.cwiseMin(grid.centroid_[f]);
    hi = hi.cwiseMax(grid.centroid_[f]);
  }
  const Vec3 extent = hi - lo;
  const double facet_size = std::sqrt(total_area / n);
  double cell = std::max({cell_size, facet_size, extent.maxCoeff() / kMaxCellsPerAxis});
  if (!(cell > 0.0) || !std::isfinite(cell)) cell = 1.0;
  grid.cell_ = cell;
  grid.origin_ = lo;
  for (int k = 0; k < 3; ++k) {
    grid.dims_[k] = static_cast<int64_t>(std::floor(extent[k] / cell)) + 1;
  }
  const int64_t total_cells = grid.dims_[0] * grid.dims_[1] * grid.dims_[2];

  std::vector<std::pair<int64_t, int32_t>> keyed(n);
  for (int32_t f = 0; f < n; ++f) {
    std::array<int64_t, 3> idx;
    for (int k = 0; k < 3; ++k) {
      const double t = std::floor((grid.centroid_[f][k] - lo[k]) / cell);
      idx[k] = std::clamp(static_cast<int64_t>(t), int64_t{0}, grid.dims_[k] - 1);
    }
    keyed[f] = {grid.Key(idx[0], idx[1], idx[2]), f};
  }
  std::sort(keyed.begin(), keyed.end());
  grid.order_.resize(n);
  for (int32_t i = 0; i < n; ++i) grid.order_[i] = keyed[i].second;

  grid.dense_ = total_cells <= std::max(kDenseCellsPerFacet * n, kDenseMinCells);
  if (grid.dense_) {
    grid.start_.assign(total_cells + 1, 0);
    for (const auto& kf : keyed) ++grid.start_[kf.first + 1];
    for (int64_t c = 0; c < total_cells; ++c) grid.start_[c + 1] += grid.start_[c];
  } else {
    for (int32_t i = 0; i < n; ++i) {
      if (i == 0 || keyed[i].first != keyed[i - 1].first) {
        grid.slot_.emplace(keyed[i].first, static_cast<int32_t>(grid.start_.size()));
        grid.start_.push_back(i);
      }
    }
    grid.start_.push_back(n);
  }
  return grid;
}

std::pair<int32_t, int32_t> FacetGrid::Cell(int64_t key) const {
  if (dense_) return {start_[key], start_[key + 1]};
  auto it = slot_.find(key);
  if (it == slot_.end()) return {0, 0};
  return {start_[it->second], start_[it->second + 1]};
}

int32_t FacetGrid::Closest(const Vec3& p) const {
  const int32_t n = NumFacets();
  int32_t best = -1;
  double best_d2 = std::numeric_limits<double>::max();
  // Ties go to the lower facet index, so the answer does not depend on the visiting order.
  auto consider = [&](int32_t f) {
    if (weighted_normal_[f].squaredNorm() == 0.0) return;
    const double d2 = PointTriangleDistanceSquared(p, corners_[f][0], corners_[f][1],
                                                   corners_[f][2]);
    if (d2 < best_d2 || (d2 == best_d2 && f < best)) {
      best_d2 = d2;
      best = f;
    }
  };
  // Rings of cells around the cell of q, the projection of p onto the grid box: a centroid in
  // ring k + 1 or beyond is at least k·cell from q, hence from p (projection onto a convex
  // set), and its facet at least k·cell − reach_.
  std::array<int64_t, 3> c;
  for (int k = 0; k < 3; ++k) {
    const double t = std::floor((p[k] - origin_[k]) / cell_);
    c[k] = static_cast<int64_t>(std::clamp(t, 0.0, static_cast<double>(dims_[k] - 1)));
  }
  const int64_t max_ring = std::max({dims_[0], dims_[1], dims_[2]});
  int64_t work = 0;
  for (int64_t ring = 0; ring <= max_ring; ++ring) {
    const int64_t z0 = std::max<int64_t>(0, c[2] - ring), z1 = std::min(dims_[2] - 1, c[2] + ring);
    const int64_t y0 = std::max<int64_t>(0, c[1] - ring), y1 = std::min(dims_[1] - 1, c[1] + ring);
    const int64_t x0 = std::max<int64_t>(0, c[0] - ring), x1 = std::min(dims_[0] - 1, c[0] + ring);
    for (int64_t iz = z0; iz <= z1; ++iz) {
      for (int64_t iy = y0; iy <= y1; ++iy) {
        const bool shell_row = std::abs(iz - c[2]) == ring || std::abs(iy - c[1]) == ring;
        // Inside the ring's cube only the two end cells of a row belong to the ring.
        const int64_t step = shell_row ? 1 : std::max<int64_t>(1, 2 * ring);
        for (int64_t ix = shell_row ? x0 : c[0] - ring; ix <= x1; ix += step) {
          if (ix < x0) continue;
          ++work;
          const auto [begin, end] = Cell(Key(ix, iy, iz));
          for (int32_t i = begin; i < end; ++i) consider(order_[i]);
        }
      }
    }
    const double bound = static_cast<double>(ring) * cell_ - reach_;
    if (best >= 0 && bound > 0.0 && best_d2 <= bound * bound) break;
    if (work > n) {  // the grid is too sparse around p: a plain scan is cheaper
      for (int32_t f = 0; f < n; ++f) consider(f);
      break;
    }
  }
  return best;
}

Vec3 FacetGrid::ReferenceNormal(const Vec3& centre, double radius) const {
  const int32_t n = NumFacets();
  const double r2 = radius * radius;
  Vec3 sum = Vec3::Zero();
  bool any = false;
  auto consider = [&](int32_t f) {
    if ((centroid_[f] - centre).squaredNorm() <= r2) {
      sum += weighted_normal_[f];
      any = true;
    }
  };
  std::array<int64_t, 3> lo, hi;
  int64_t cells = 1;
  for (int k = 0; k < 3; ++k) {
    const double top = static_cast<double>(dims_[k] - 1);
    lo[k] = static_cast<int64_t>(
        std::clamp(std::floor((centre[k] - radius - origin_[k]) / cell_), 0.0, top));
    hi[k] = static_cast<int64_t>(
        std::clamp(std::floor((centre[k] + radius - origin_[k]) / cell_), 0.0, top));
    cells *= hi[k] - lo[k] + 1;
  }
  if (cells > n) {
    for (int32_t f = 0; f < n; ++f) consider(f);
  } else {
    for (int64_t iz = lo[2]; iz <= hi[2]; ++iz) {
      for (int64_t iy = lo[1]; iy <= hi[1]; ++iy) {
        for (int64_t ix = lo[0]; ix <= hi[0]; ++ix) {
          const auto [begin, end] = Cell(Key(ix, iy, iz));
          for (int32_t i = begin; i < end; ++i) consider(order_[i]);
        }
      }
    }
  }
  if (any && sum.norm() > 0.0) return Normalised(sum);
  const int32_t closest = Closest(centre);
  return closest >= 0 ? Normalised(weighted_normal_[closest]) : Vec3::Zero();
}

absl::StatusOr<ReferenceNormalIndex> ReferenceNormalIndex::Build(const ShellMesh& mesh,
                                                                  const Brep& geometry) {
  RETURN_IF_ERROR(CheckMeshElements(mesh));
  const int32_t num_elements = mesh.NumElements();
  const int num_faces = static_cast<int>(geometry.faces.size());
  ReferenceNormalIndex index;
  index.geometry_ = &geometry;
  index.face_of_.resize(num_elements);
  std::vector<double> radius_sum(num_faces, 0.0);
  std::vector<int32_t> first_element(num_faces, -1), count(num_faces, 0);
  for (int32_t e = 0; e < num_elements; ++e) {
    const int corners = mesh.NumCorners(e);
    std::array<Vec3, 4> p;
    for (int k = 0; k < corners; ++k) p[k] = mesh.xyz[mesh.element_nodes[e][k]];
    const int face = geometry.FaceIndex(mesh.element_face[e]);
    if (face < 0 || face >= num_faces) {
      return absl::InvalidArgumentError(
          absl::StrFormat("element %d: face tag %d is not a face of the geometry",
                          mesh.element_tags[e], mesh.element_face[e]));
    }
    index.face_of_[e] = face;
    radius_sum[face] += ElementBallOf(Corners(p.data(), corners)).radius;
    if (first_element[face] < 0) first_element[face] = e;
    ++count[face];
  }

  std::vector<int> used;
  for (int f = 0; f < num_faces; ++f) {
    if (count[f] > 0) used.push_back(f);
  }
  index.grids_.resize(num_faces);
  std::vector<absl::Status> errors(used.size());
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, static_cast<int64_t>(used.size()), 1),
                    [&](const tbb::blocked_range<int64_t>& range) {
    for (int64_t i = range.begin(); i != range.end(); ++i) {
      const int f = used[i];
      absl::StatusOr<FacetGrid> grid = FacetGrid::Build(geometry, f, radius_sum[f] / count[f]);
      if (grid.ok()) {
        index.grids_[f].emplace(*std::move(grid));
      } else {
        errors[i] = grid.status();
      }
    }
  });
  for (size_t i = 0; i < used.size(); ++i) {
    if (!errors[i].ok()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("element %d: %s", mesh.element_tags[first_element[used[i]]],
                          errors[i].message()));
    }
  }
  return index;
}

absl::StatusOr<std::vector<Vec3>> ReferenceNormalIndex::Compute(const ShellMesh& mesh) const {
  RETURN_IF_ERROR(CheckMeshElements(mesh));
  const int32_t num_elements = mesh.NumElements();
  if (static_cast<size_t>(num_elements) != face_of_.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("reference normals: the index was built for %d elements, the mesh has %d",
                        face_of_.size(), num_elements));
  }
  for (int32_t e = 0; e < num_elements; ++e) {
    if (geometry_->FaceIndex(mesh.element_face[e]) != face_of_[e]) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "element %d: face tag %d differs from the mesh the reference-normal index was built for",
          mesh.element_tags[e], mesh.element_face[e]));
    }
  }
  std::vector<Vec3> normals(num_elements);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, num_elements, 1024),
                    [&](const tbb::blocked_range<int64_t>& range) {
    for (int64_t e = range.begin(); e != range.end(); ++e) {
      const int corners = mesh.NumCorners(static_cast<int32_t>(e));
      std::array<Vec3, 4> p;
      for (int k = 0; k < corners; ++k) p[k] = mesh.xyz[mesh.element_nodes[e][k]];
      const ElementBall ball = ElementBallOf(Corners(p.data(), corners));
      normals[e] = grids_[face_of_[e]]->ReferenceNormal(ball.centre, ball.radius);
    }
  });
  return normals;
}

absl::StatusOr<std::vector<Vec3>> ComputeReferenceNormals(const ShellMesh& mesh,
                                                          const Brep& geometry) {
  ASSIGN_OR_RETURN(ReferenceNormalIndex index, ReferenceNormalIndex::Build(mesh, geometry));
  return index.Compute(mesh);
}

}  // namespace shellsmooth::quality
