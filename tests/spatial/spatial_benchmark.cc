// Benchmark of the spatial indexes on a real case (default: casting_ribs_large), not a test:
//   build-*/bin/spatial_benchmark [CASE_DIR]
// Compares our AabbTree (core/spatial/aabb_tree.h) with Boost.Geometry's rtree for building
// every face and curve index of the case and for exact closest-facet queries, and times the
// locator queries the smoother makes (3D closest point on faces and curves, uv location).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>

#include "Eigen/Eigenvalues"
#include "Eigen/Geometry"
#include "core/brep/brep_builder.h"
#include "core/io/msh_reader.h"
#include "core/mesh/mesh_builder.h"
#include "core/spatial/closest_point.h"
#include "core/spatial/geometry_index.h"
#include "core/spatial/uv_locator.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"
#include "tbb/task_arena.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using BPoint = bg::model::point<double, 3, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;
using BValue = std::pair<BBox, int32_t>;
using BTree = bgi::rtree<BValue, bgi::quadratic<16>>;

// The machine is shared: single-thread query timings use the thread's CPU time, which does
// not count time spent descheduled; parallel builds report wall and process CPU time.
double CpuNow(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
struct Clock {
  struct time_point {
    double thread_cpu;
  };
  static time_point now() { return {CpuNow(CLOCK_THREAD_CPUTIME_ID)}; }
};
double Seconds(Clock::time_point t0) { return CpuNow(CLOCK_THREAD_CPUTIME_ID) - t0.thread_cpu; }

struct Timing {
  double wall = 0.0;
  double cpu = 0.0;  // process CPU time (all threads)
};
// Best of `repeats` runs of f (by wall time).
template <class F>
Timing BestOf(int repeats, F&& f) {
  Timing best{std::numeric_limits<double>::infinity(), 0.0};
  for (int r = 0; r < repeats; ++r) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = CpuNow(CLOCK_PROCESS_CPUTIME_ID);
    f();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const double cpu = CpuNow(CLOCK_PROCESS_CPUTIME_ID) - c0;
    if (wall < best.wall) best = {wall, cpu};
  }
  return best;
}

struct BoostFace {
  BTree tree;
  std::vector<std::array<Vec3, 3>> corners;
};

BBox ToBox(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  return BBox(BPoint(lo.x(), lo.y(), lo.z()), BPoint(hi.x(), hi.y(), hi.z()));
}

double BoxDistanceSq(const Vec3& p, const BBox& b) {
  const Vec3 lo(bg::get<bg::min_corner, 0>(b), bg::get<bg::min_corner, 1>(b),
                bg::get<bg::min_corner, 2>(b));
  const Vec3 hi(bg::get<bg::max_corner, 0>(b), bg::get<bg::max_corner, 1>(b),
                bg::get<bg::max_corner, 2>(b));
  return AabbTree<3>::BoxDistanceSq(p, lo, hi);
}

double TriangleDistanceSq(const std::array<Vec3, 3>& c, const Vec3& x) {
  const auto l = ClosestOnTriangle<3>(x, c[0], c[1], c[2]);
  return (x - (l[0] * c[0] + l[1] * c[1] + l[2] * c[2])).squaredNorm();
}

// Exact closest facet with Boost: incremental nearest-box iteration, stopped when the next
// box is farther than the best facet found.
std::pair<int32_t, double> BoostClosest(const BoostFace& f, const Vec3& x) {
  double best = std::numeric_limits<double>::infinity();
  int32_t best_i = -1;
  for (auto it = f.tree.qbegin(bgi::nearest(BPoint(x.x(), x.y(), x.z()),
                                            static_cast<unsigned>(f.tree.size())));
       it != f.tree.qend(); ++it) {
    if (BoxDistanceSq(x, it->first) >= best) break;
    const double d = TriangleDistanceSq(f.corners[it->second], x);
    if (d < best) {
      best = d;
      best_i = it->second;
    }
  }
  return {best_i, best};
}

// The other way to an exact closest facet with Boost: the nearest box gives an upper bound d
// (its facet's distance), then every facet whose box meets the cube [x − d, x + d] is tested.
std::pair<int32_t, double> BoostClosestTwoPhase(const BoostFace& f, const Vec3& x,
                                                std::vector<BValue>& scratch) {
  scratch.clear();
  const BPoint p(x.x(), x.y(), x.z());
  f.tree.query(bgi::nearest(p, 1), std::back_inserter(scratch));
  if (scratch.empty()) return {-1, std::numeric_limits<double>::infinity()};
  int32_t best_i = scratch[0].second;
  double best = TriangleDistanceSq(f.corners[best_i], x);
  const double d = std::sqrt(best);
  const BBox cube(BPoint(x.x() - d, x.y() - d, x.z() - d), BPoint(x.x() + d, x.y() + d, x.z() + d));
  scratch.clear();
  f.tree.query(bgi::intersects(cube), std::back_inserter(scratch));
  for (const BValue& v : scratch) {
    const double dv = TriangleDistanceSq(f.corners[v.second], x);
    if (dv < best) {
      best = dv;
      best_i = v.second;
    }
  }
  return {best_i, best};
}

int Run(const std::filesystem::path& dir) {
  auto gdoc = ReadMshFile(testing::CaseGeometry(dir));
  if (!gdoc.ok()) return std::fprintf(stderr, "%s\n", gdoc.status().ToString().c_str()), 1;
  auto brep = BuildBrep(*gdoc, "geometry.msh");
  if (!brep.ok()) return std::fprintf(stderr, "%s\n", brep.status().ToString().c_str()), 1;
  auto mdoc = ReadMshFile(testing::CaseMesh(dir));
  if (!mdoc.ok()) return std::fprintf(stderr, "%s\n", mdoc.status().ToString().c_str()), 1;
  auto mesh = BuildShellMesh(*mdoc, "mesh.msh");
  if (!mesh.ok()) return std::fprintf(stderr, "%s\n", mesh.status().ToString().c_str()), 1;
  int64_t num_facets = 0, num_segments = 0;
  for (const BrepFace& f : brep->faces) num_facets += static_cast<int64_t>(f.facets.size());
  for (const BrepCurve& c : brep->curves) {
    num_segments += std::max<int64_t>(0, static_cast<int64_t>(c.polyline.size()) - 1);
  }
  std::printf("case %s: %zu faces, %lld facets, %zu curves, %lld segments, %d nodes\n",
              dir.filename().c_str(), brep->faces.size(), static_cast<long long>(num_facets),
              brep->curves.size(), static_cast<long long>(num_segments), mesh->NumNodes());

  // ---- Construction of all indexes.
  absl::StatusOr<GeometryIndex> index = absl::UnknownError("not built");
  const Timing own_build = BestOf(5, [&] { index = GeometryIndex::Build(*brep); });
  if (!index.ok()) return std::fprintf(stderr, "%s\n", index.status().ToString().c_str()), 1;
  // Locators by index (a face without facets / a degenerate curve has none: not queried).
  std::vector<const FaceLocator*> face_loc(brep->faces.size());
  std::vector<const CurveLocator*> curve_loc(brep->curves.size());
  for (size_t f = 0; f < face_loc.size(); ++f) face_loc[f] = index->face(static_cast<int>(f));
  for (size_t c = 0; c < curve_loc.size(); ++c) curve_loc[c] = index->curve(static_cast<int>(c));
  for (size_t f = 0; f < face_loc.size(); ++f) {
    if (face_loc[f] == nullptr) {
      std::fprintf(stderr, "face %d has no facets; this benchmark needs facets on every face\n",
                   brep->faces[f].tag);
      return 1;
    }
  }
  std::vector<BoostFace> bfaces(brep->faces.size());
  std::vector<BTree> bcurves(brep->curves.size());
  const int nf = static_cast<int>(brep->faces.size());
  const int nc = static_cast<int>(brep->curves.size());
  const Timing boost_build = BestOf(5, [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, nf + nc), [&](const tbb::blocked_range<int>& r) {
      for (int i = r.begin(); i != r.end(); ++i) {
        std::vector<BValue> values;
        if (i < nf) {
          const BrepFace& face = brep->faces[i];
          BoostFace& bf = bfaces[i];
          bf.corners.resize(face.facets.size());
          values.reserve(face.facets.size());
          for (size_t k = 0; k < face.facets.size(); ++k) {
            for (int j = 0; j < 3; ++j) bf.corners[k][j] = brep->points[face.facets[k][j]];
            values.emplace_back(ToBox(bf.corners[k][0], bf.corners[k][1], bf.corners[k][2]),
                                static_cast<int32_t>(k));
          }
          bf.tree = BTree(values.begin(), values.end());  // packing (STR-like bulk load)
        } else {
          const BrepCurve& c = brep->curves[i - nf];
          for (size_t k = 0; k + 1 < c.polyline.size(); ++k) {
            const Vec3& a = brep->points[c.polyline[k]];
            const Vec3& b = brep->points[c.polyline[k + 1]];
            values.emplace_back(ToBox(a, b, b), static_cast<int32_t>(k));
          }
          bcurves[i - nf] = BTree(values.begin(), values.end());
        }
      }
    });
  });
  std::printf("tbb max concurrency %d\n", tbb::this_task_arena::max_concurrency());
  std::printf("build all indexes (tbb, best of 5 by wall time): AabbTree %.1f ms wall / %.1f ms "
              "CPU, Boost rtree %.1f ms wall / %.1f ms CPU\n",
              own_build.wall * 1e3, own_build.cpu * 1e3, boost_build.wall * 1e3,
              boost_build.cpu * 1e3);

  // ---- Random points near the surface: a random facet (uniform over all facets), a random
  // point in it, offset along its normal by up to ± its longest edge.
  std::mt19937 rng(12345);
  std::vector<std::pair<int, int>> facet_refs;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < static_cast<int>(brep->faces[f].facets.size()); ++k) {
      facet_refs.emplace_back(f, k);
    }
  }
  const int num_queries = 200000;
  std::vector<std::pair<int, Vec3>> queries(num_queries);
  std::uniform_int_distribution<size_t> pick(0, facet_refs.size() - 1);
  std::uniform_real_distribution<double> u01(0.0, 1.0), um1(-1.0, 1.0);
  for (auto& [face, x] : queries) {
    const auto [f, k] = facet_refs[pick(rng)];
    const auto& c = face_loc.at(f)->Corners(k);
    double a = u01(rng), b = u01(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Vec3 n = (c[1] - c[0]).cross(c[2] - c[0]).normalized();
    const double h = std::max({(c[1] - c[0]).norm(), (c[2] - c[1]).norm(), (c[0] - c[2]).norm()});
    face = f;
    x = (1 - a - b) * c[0] + a * c[1] + b * c[2] + um1(rng) * h * n;
  }
  double checksum = 0;
  int mismatches = 0;
  std::vector<double> own_d(num_queries);
  auto t0 = Clock::now();
  for (int q = 0; q < num_queries; ++q) {
    own_d[q] = face_loc.at(queries[q].first)->Closest(queries[q].second).distance;
  }
  const double own_q = Seconds(t0) / num_queries;
  t0 = Clock::now();
  for (int q = 0; q < num_queries; ++q) {
    const double d = std::sqrt(BoostClosest(bfaces[queries[q].first], queries[q].second).second);
    if (std::abs(d - own_d[q]) > 1e-9 * (1 + d)) ++mismatches;
    checksum += d;
  }
  const double boost_q = Seconds(t0) / num_queries;
  std::vector<BValue> scratch;
  t0 = Clock::now();
  for (int q = 0; q < num_queries; ++q) {
    const double d =
        std::sqrt(BoostClosestTwoPhase(bfaces[queries[q].first], queries[q].second, scratch).second);
    if (std::abs(d - own_d[q]) > 1e-9 * (1 + d)) ++mismatches;
    checksum += d;
  }
  const double boost2_q = Seconds(t0) / num_queries;
  std::printf("3D closest facet, random points near the surface (1 thread): AabbTree %.2f us, "
              "Boost rtree %.2f us (incremental nearest) / %.2f us (nearest box + box query) per "
              "query (%d distance mismatches)\n",
              own_q * 1e6, boost_q * 1e6, boost2_q * 1e6, mismatches);

  // ---- Mesh nodes: face nodes on their face, curve nodes on their curve.
  std::vector<std::pair<int, Vec3>> face_nodes, curve_nodes;
  for (int32_t i = 0; i < mesh->NumNodes(); ++i) {
    const EntityRef r = mesh->classification[i];
    if (r.dim == EntityDim::kFace) face_nodes.emplace_back(brep->FaceIndex(r.tag), mesh->xyz[i]);
    if (r.dim == EntityDim::kCurve) {
      curve_nodes.emplace_back(brep->CurveIndex(r.tag), mesh->xyz[i]);
    }
  }
  std::vector<int32_t> facet_of(face_nodes.size()), seg_of(curve_nodes.size());
  t0 = Clock::now();
  for (size_t i = 0; i < face_nodes.size(); ++i) {
    facet_of[i] = face_loc.at(face_nodes[i].first)->Closest(face_nodes[i].second).facet;
  }
  const double face_node_q = Seconds(t0) / static_cast<double>(face_nodes.size());
  t0 = Clock::now();
  for (size_t i = 0; i < face_nodes.size(); ++i) {
    checksum += BoostClosest(bfaces[face_nodes[i].first], face_nodes[i].second).second;
  }
  const double face_node_boost = Seconds(t0) / static_cast<double>(face_nodes.size());
  t0 = Clock::now();
  for (size_t i = 0; i < face_nodes.size(); ++i) {
    checksum +=
        BoostClosestTwoPhase(bfaces[face_nodes[i].first], face_nodes[i].second, scratch).second;
  }
  const double face_node_boost2 = Seconds(t0) / static_cast<double>(face_nodes.size());
  t0 = Clock::now();
  for (size_t i = 0; i < face_nodes.size(); ++i) {
    checksum += face_loc.at(face_nodes[i].first)->Closest(face_nodes[i].second, facet_of[i]).distance;
  }
  const double face_node_hint = Seconds(t0) / static_cast<double>(face_nodes.size());
  t0 = Clock::now();
  for (size_t i = 0; i < curve_nodes.size(); ++i) {
    seg_of[i] = curve_loc.at(curve_nodes[i].first)->Closest(curve_nodes[i].second).segment;
  }
  const double curve_node_q = Seconds(t0) / static_cast<double>(curve_nodes.size());
  t0 = Clock::now();
  for (size_t i = 0; i < curve_nodes.size(); ++i) {
    checksum += curve_loc.at(curve_nodes[i].first)
                    ->ClosestNear(curve_nodes[i].second, seg_of[i], 1e-3)
                    .distance;
  }
  const double curve_node_hint = Seconds(t0) / static_cast<double>(curve_nodes.size());
  std::printf("mesh nodes (1 thread): %zu face nodes: AabbTree %.2f us (with hint %.2f us), "
              "Boost rtree %.2f / %.2f us; %zu curve nodes: %.2f us (ClosestNear with hint %.2f "
              "us)\n",
              face_nodes.size(), face_node_q * 1e6, face_node_hint * 1e6, face_node_boost * 1e6,
              face_node_boost2 * 1e6,
              curve_nodes.size(), curve_node_q * 1e6, curve_node_hint * 1e6);

  // ---- uv location. Stand-in parametrisation: each face's facets projected onto the plane
  // of its two principal directions (bijective on planar faces, maybe folded on curved ones;
  // the query cost is what is measured here).
  std::vector<UvLocator> uv;
  std::vector<std::vector<std::array<Vec2, 3>>> uv_tris(nf);
  uv.reserve(nf);
  t0 = Clock::now();
  for (int f = 0; f < nf; ++f) {
    const FaceLocator* face = face_loc.at(f);
    Vec3 mean = Vec3::Zero();
    for (int k = 0; k < face->NumFacets(); ++k) {
      for (const Vec3& p : face->Corners(k)) mean += p;
    }
    mean /= 3.0 * face->NumFacets();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int k = 0; k < face->NumFacets(); ++k) {
      for (const Vec3& p : face->Corners(k)) cov += (p - mean) * (p - mean).transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Vec3 e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
    for (int k = 0; k < face->NumFacets(); ++k) {
      std::array<Vec2, 3> t;
      for (int j = 0; j < 3; ++j) {
        const Vec3 d = face->Corners(k)[j] - mean;
        t[j] = Vec2(d.dot(e1), d.dot(e2));
      }
      uv_tris[f].push_back(t);
    }
  }
  const double uv_prep = Seconds(t0);
  const Timing uv_build = BestOf(3, [&] {
    uv.clear();
    for (int f = 0; f < nf; ++f) {
      uv.push_back(*std::move(UvLocator::Create(uv_tris[f], brep->faces[f].tag)));
    }
  });
  std::vector<std::tuple<int, int, Vec2>> uv_queries(num_queries);
  for (auto& [f, k, p] : uv_queries) {
    std::tie(f, k) = facet_refs[pick(rng)];
    double a = u01(rng), b = u01(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const auto& t = uv_tris[f][k];
    p = (1 - a - b) * t[0] + a * t[1] + b * t[2];
  }
  int outside = 0;
  t0 = Clock::now();
  for (const auto& [f, k, p] : uv_queries) outside += uv[f].Locate(p).inside ? 0 : 1;
  const double uv_q = Seconds(t0) / num_queries;
  // With a hint: a neighbour of the true facet (a node that moved into the next facet).
  t0 = Clock::now();
  for (const auto& [f, k, p] : uv_queries) {
    const int32_t nb = uv[f].Neighbour(k, 0);
    outside += uv[f].Locate(p, nb >= 0 ? nb : k).inside ? 0 : 1;
  }
  const double uv_hint_q = Seconds(t0) / num_queries;
  std::printf("uv location (1 thread, %zu faces; build of all, serial, best of 3: %.1f ms wall / "
              "%.1f ms CPU; uv prep %.1f ms): %.2f us per query, %.2f us with a neighbouring hint "
              "facet (%d not inside)\n",
              uv.size(), uv_build.wall * 1e3, uv_build.cpu * 1e3, uv_prep * 1e3, uv_q * 1e6, uv_hint_q * 1e6, outside);
  std::printf("(checksum %g)\n", checksum);
  return 0;
}

}  // namespace
}  // namespace shellsmooth

int main(int argc, char** argv) {
  std::filesystem::path dir =
      argc > 1 ? std::filesystem::path(argv[1])
               : shellsmooth::testing::CaseDir("casting_ribs_large");
  if (dir.empty()) {
    std::fprintf(stderr, "case casting_ribs_large not found under %s; pass a case folder\n",
                 shellsmooth::testing::BundledDataDir().c_str());
    return 1;
  }
  return shellsmooth::Run(dir);
}
