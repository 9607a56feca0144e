#include "core/param/parametrize_face.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <functional>
#include <limits>
#include <cmath>
#include <numbers>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "core/param/boundary_polygon.h"
#include "core/param/sparse_solve.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace shellsmooth {
namespace {

// One non-degenerate curve use of a loop, laid out along the loop's point sequence.
struct LoopUse {
  int32_t curve = -1;
  bool reversed = false;
  int start = 0;  // position of its first traversed point in LoopPath::points
  int count = 0;  // polyline size - 1: positions start .. start+count-1 are its own
};

// A boundary loop as a cyclic sequence of Brep points (each curve's last point is the next one's
// first and is stored once).
struct LoopPath {
  int loop = -1;  // index into BrepFace::loops
  std::vector<int32_t> points;
  std::vector<LoopUse> uses;
  std::vector<double> arc;  // cumulative 3D length at each position, arc[0] = 0
  double length = 0.0;      // closed length
};

// Around point p, from the loop edge a → p, walks the facets of the wedge on the face's side
// (sign +1: the facets hold a → p, the face is on the loop's left; −1: on its right) until an
// edge p → z with z in `targets`, and returns z; -1 when the walk leaves the facets first.
// `fan`: the face's facets that have p as a corner.
int32_t WedgeExit(const std::vector<std::array<int32_t, 3>>& fan, int32_t p, int32_t a, int sign,
                  const absl::flat_hash_set<int32_t>& targets) {
  auto corner = [p](const std::array<int32_t, 3>& f) {
    return f[0] == p ? 0 : (f[1] == p ? 1 : 2);
  };
  auto after = [&](const std::array<int32_t, 3>& f) { return f[static_cast<size_t>((corner(f) + 1) % 3)]; };
  auto before = [&](const std::array<int32_t, 3>& f) { return f[static_cast<size_t>((corner(f) + 2) % 3)]; };
  int32_t from = a;
  for (size_t step = 0; step <= fan.size(); ++step) {
    const std::array<int32_t, 3>* next = nullptr;
    for (const auto& f : fan) {
      if ((sign > 0 ? before(f) : after(f)) == from) {
        next = &f;
        break;
      }
    }
    if (next == nullptr) return -1;
    from = sign > 0 ? after(*next) : before(*next);
    if (targets.contains(from)) return from;
  }
  return -1;
}

// `orientation(a, b)` for Brep points a, b: +1 when a facet holds the directed edge a → b and none
// b → a, -1 for the converse, 0 otherwise (seam edges, no edge).
//
// Between two seam uses, a run of other uses that comes back to its first point (the circles at
// the ends of a pipe) chains in either direction, so the loop's direction for it carries no
// information; such runs are turned to agree with the loop's first run of known orientation
// relative to the facets, so that the whole cut boundary has the face on one side.
absl::StatusOr<std::vector<LoopPath>> ChainLoops(
    const Brep& brep, const BrepFace& face,
    const std::function<int(int32_t, int32_t)>& orientation) {
  std::vector<LoopPath> paths;
  const int64_t num_points = static_cast<int64_t>(brep.points.size());
  for (size_t l = 0; l < face.loops.size(); ++l) {
    LoopPath path;
    path.loop = static_cast<int>(l);
    std::vector<std::pair<int32_t, int32_t>> ends;  // first / last traversed point per use
    std::vector<CurveUse> uses;
    for (const CurveUse& use : face.loops[l]) {
      if (use.curve < 0 || use.curve >= static_cast<int32_t>(brep.curves.size())) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face tag %d, loop %d: curve index %d out of range", face.tag, l, use.curve));
      }
      const BrepCurve& curve = brep.curves[static_cast<size_t>(use.curve)];
      if (curve.polyline.size() < 2) continue;  // degenerate curve: no segments
      for (int32_t p : curve.polyline) {
        if (p < 0 || p >= num_points) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "curve tag %d: polyline point index %d out of range", curve.tag, p));
        }
      }
      uses.push_back(use);
    }
    {
      absl::flat_hash_map<int32_t, int> uses_of_curve;
      for (const CurveUse& use : uses) ++uses_of_curve[use.curve];
      auto is_seam = [&](const CurveUse& use) { return uses_of_curve[use.curve] > 1; };
      // Orientation of a use relative to the facets, from its first segment.
      auto use_sign = [&](const CurveUse& use) {
        const auto& pl = brep.curves[static_cast<size_t>(use.curve)].polyline;
        const size_t m = pl.size();
        return use.reversed ? orientation(pl[m - 1], pl[m - 2]) : orientation(pl[0], pl[1]);
      };
      auto first_point = [&](const CurveUse& use) {
        const auto& pl = brep.curves[static_cast<size_t>(use.curve)].polyline;
        return use.reversed ? pl.back() : pl.front();
      };
      auto last_point = [&](const CurveUse& use) {
        const auto& pl = brep.curves[static_cast<size_t>(use.curve)].polyline;
        return use.reversed ? pl.front() : pl.back();
      };
      auto seam_it = std::find_if(uses.begin(), uses.end(), is_seam);
      if (seam_it != uses.end()) {
        const std::ptrdiff_t shift = seam_it - uses.begin();
        std::rotate(uses.begin(), seam_it, uses.end());
        // Runs of non-seam uses between seam uses; a closed run (back at its first point) chains
        // in either direction and is turned to agree with the first run of known orientation.
        int reference = 0;
        size_t b = 0;
        while (b < uses.size()) {
          if (is_seam(uses[b])) {
            ++b;
            continue;
          }
          size_t run_end = b;
          while (run_end < uses.size() && !is_seam(uses[run_end])) ++run_end;
          // The run splits into closed pieces, each back at its first point (two holes that
          // touch the seam at one point follow each other in one run), and an open rest; each
          // piece is oriented on its own.
          while (b < run_end) {
            size_t e = b;
            while (e < run_end && last_point(uses[e]) != first_point(uses[b])) ++e;
            e = e < run_end ? e + 1 : run_end;
            int sign = 0;
            for (size_t i = b; i < e; ++i) sign += use_sign(uses[i]);
            sign = sign > 0 ? 1 : (sign < 0 ? -1 : 0);
            if (reference == 0) {
              reference = sign;
            } else if (sign == -reference && first_point(uses[b]) == last_point(uses[e - 1])) {
              std::reverse(uses.begin() + static_cast<std::ptrdiff_t>(b),
                           uses.begin() + static_cast<std::ptrdiff_t>(e));
              for (size_t i = b; i < e; ++i) uses[i].reversed = !uses[i].reversed;
            }
            b = e;
          }
        }
        std::rotate(uses.begin(), uses.end() - shift, uses.end());  // back to the loop's order
        // Where several uses start at one point (holes touching the seam there), the file's
        // order may put a closed piece at the wrong visit of the point: re-chain so that each
        // use is followed by the one that leaves the point through the same wedge of facets.
        absl::flat_hash_map<int32_t, int> starts_at;
        for (const CurveUse& use : uses) ++starts_at[first_point(use)];
        absl::erase_if(starts_at, [](const auto& kv) { return kv.second < 2; });
        if (reference != 0 && !starts_at.empty()) {
          absl::flat_hash_map<int32_t, std::vector<std::array<int32_t, 3>>> fans;
          for (const auto& f : face.facets) {
            for (int32_t v : f) {
              if (starts_at.contains(v)) fans[v].push_back(f);
            }
          }
          auto second_point = [&](const CurveUse& use) {
            const auto& pl = brep.curves[static_cast<size_t>(use.curve)].polyline;
            return use.reversed ? pl[pl.size() - 2] : pl[1];
          };
          auto second_last_point = [&](const CurveUse& use) {
            const auto& pl = brep.curves[static_cast<size_t>(use.curve)].polyline;
            return use.reversed ? pl[1] : pl[pl.size() - 2];
          };
          std::vector<bool> taken(uses.size(), false);
          std::vector<CurveUse> chained = {uses[0]};
          taken[0] = true;
          bool ok = true;
          while (ok && chained.size() < uses.size()) {
            const int32_t at = last_point(chained.back());
            std::vector<size_t> leaving;
            for (size_t i = 0; i < uses.size(); ++i) {
              if (!taken[i] && first_point(uses[i]) == at) leaving.push_back(i);
            }
            size_t pick = uses.size();
            if (leaving.size() == 1) {
              pick = leaving[0];
            } else if (leaving.size() > 1) {
              absl::flat_hash_set<int32_t> targets;
              for (size_t i : leaving) targets.insert(second_point(uses[i]));
              const int32_t z =
                  WedgeExit(fans[at], at, second_last_point(chained.back()), reference, targets);
              for (size_t i : leaving) {
                if (second_point(uses[i]) == z) {
                  pick = i;
                  break;
                }
              }
            }
            ok = pick < uses.size();
            if (ok) {
              taken[pick] = true;
              chained.push_back(uses[pick]);
            }
          }
          if (ok) uses = std::move(chained);
        }
      }
    }
    for (const CurveUse& use : uses) {
      const BrepCurve& curve = brep.curves[static_cast<size_t>(use.curve)];
      const int size = static_cast<int>(curve.polyline.size());
      LoopUse lu{use.curve, use.reversed, static_cast<int>(path.points.size()), size - 1};
      for (int i = 0; i + 1 < size; ++i) {
        path.points.push_back(curve.polyline[static_cast<size_t>(use.reversed ? size - 1 - i : i)]);
      }
      ends.emplace_back(curve.polyline[static_cast<size_t>(use.reversed ? size - 1 : 0)],
                        curve.polyline[static_cast<size_t>(use.reversed ? 0 : size - 1)]);
      path.uses.push_back(lu);
    }
    if (path.uses.empty()) continue;
    for (size_t u = 0; u < ends.size(); ++u) {
      const size_t next = (u + 1) % ends.size();
      if (ends[u].second != ends[next].first) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face tag %d, loop %d: curve tag %d ends at point tag %d but the next curve tag %d "
            "starts at point tag %d",
            face.tag, l, brep.curves[static_cast<size_t>(path.uses[u].curve)].tag,
            brep.point_tags[static_cast<size_t>(ends[u].second)],
            brep.curves[static_cast<size_t>(path.uses[next].curve)].tag,
            brep.point_tags[static_cast<size_t>(ends[next].first)]));
      }
    }
    const int n = static_cast<int>(path.points.size());
    if (n < 3) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "face tag %d, loop %d has only %d boundary points", face.tag, l, n));
    }
    path.arc.resize(static_cast<size_t>(n));
    double s = 0.0;
    for (int k = 0; k < n; ++k) {
      path.arc[static_cast<size_t>(k)] = s;
      s += (brep.points[static_cast<size_t>(path.points[static_cast<size_t>((k + 1) % n)])] -
            brep.points[static_cast<size_t>(path.points[static_cast<size_t>(k)])])
               .norm();
    }
    path.length = s;
    if (!(s > 0.0) || !std::isfinite(s)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "face tag %d, loop %d has zero or non-finite length", face.tag, l));
    }
    paths.push_back(std::move(path));
  }
  return paths;
}

// Corners (facet, corner) of every local vertex, compressed rows.
struct VertexCorners {
  std::vector<int32_t> offset;                  // #L+1
  std::vector<std::pair<int32_t, int8_t>> list;  // (facet, corner 0..2)
};

VertexCorners BuildVertexCorners(const std::vector<std::array<int32_t, 3>>& facets,
                                 int num_vertices) {
  VertexCorners vc;
  vc.offset.assign(static_cast<size_t>(num_vertices) + 1, 0);
  for (const auto& f : facets) {
    for (int32_t v : f) ++vc.offset[static_cast<size_t>(v) + 1];
  }
  for (size_t i = 1; i < vc.offset.size(); ++i) vc.offset[i] += vc.offset[i - 1];
  vc.list.resize(facets.size() * 3);
  std::vector<int32_t> fill(vc.offset.begin(), vc.offset.end() - 1);
  for (size_t t = 0; t < facets.size(); ++t) {
    for (int8_t k = 0; k < 3; ++k) {
      vc.list[static_cast<size_t>(fill[static_cast<size_t>(facets[t][static_cast<size_t>(k)])]++)] =
          {static_cast<int32_t>(t), k};
    }
  }
  return vc;
}

// Does some facet contain the directed edge a → b?
bool HasDirectedEdge(const VertexCorners& vc, const std::vector<std::array<int32_t, 3>>& facets,
                     int32_t a, int32_t b) {
  for (int32_t i = vc.offset[static_cast<size_t>(a)]; i < vc.offset[static_cast<size_t>(a) + 1];
       ++i) {
    const auto [t, k] = vc.list[static_cast<size_t>(i)];
    if (facets[static_cast<size_t>(t)][static_cast<size_t>((k + 1) % 3)] == b) return true;
  }
  return false;
}

// tan(α/2) of the angle α between e1 and e2, robustly (finite for α → π).
double TanHalfAngle(const Vec3& e1, const Vec3& e2) {
  const double l1l2 = e1.norm() * e2.norm();
  const double denom = std::max(l1l2 + e1.dot(e2), 1e-12 * l1l2);
  return e1.cross(e2).norm() / std::max(denom, 1e-300);
}

}  // namespace

absl::StatusOr<FaceParametrization> ParametrizeFace(const Brep& brep, int face_index,
                                                    const ParamOptions& options) {
  if (face_index < 0 || face_index >= static_cast<int>(brep.faces.size())) {
    return absl::OutOfRangeError(absl::StrFormat("face index %d out of range [0, %d)", face_index,
                                                 brep.faces.size()));
  }
  const BrepFace& face = brep.faces[static_cast<size_t>(face_index)];
  FaceParametrization param;
  param.face = face_index;
  param.face_tag = face.tag;
  if (face.facets.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat("face tag %d has no facets", face.tag));
  }

  // Local vertices: one per Brep point of the facets (seam copies are appended below).
  const int64_t num_points = static_cast<int64_t>(brep.points.size());
  absl::flat_hash_map<int32_t, int32_t> local_of;
  local_of.reserve(face.facets.size());
  param.facets.resize(face.facets.size());
  for (size_t t = 0; t < face.facets.size(); ++t) {
    for (size_t k = 0; k < 3; ++k) {
      const int32_t p = face.facets[t][k];
      if (p < 0 || p >= num_points) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face tag %d, facet %d: point index %d out of range", face.tag, t, p));
      }
      auto [it, inserted] = local_of.try_emplace(p, static_cast<int32_t>(param.points.size()));
      if (inserted) param.points.push_back(p);
      param.facets[t][k] = it->second;
    }
  }
  const int num_base = static_cast<int>(param.points.size());

  const VertexCorners vc = BuildVertexCorners(param.facets, num_base);
  auto orientation = [&](int32_t a, int32_t b) {
    auto ia = local_of.find(a), ib = local_of.find(b);
    if (ia == local_of.end() || ib == local_of.end()) return 0;
    const bool fwd = HasDirectedEdge(vc, param.facets, ia->second, ib->second);
    const bool bwd = HasDirectedEdge(vc, param.facets, ib->second, ia->second);
    return fwd == bwd ? 0 : (fwd ? 1 : -1);
  };
  ASSIGN_OR_RETURN(std::vector<LoopPath> loops, ChainLoops(brep, face, orientation));
  if (loops.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "face tag %d is closed (no boundary loop with curve points); a closed face needs a seam "
        "curve to be parametrised",
        face.tag));
  }
  param.num_loops = static_cast<int>(loops.size());

  // Seams: a curve used twice by one loop, once each way. Curves may not be shared by loops.
  int outer = -1;
  {
    absl::flat_hash_map<int32_t, std::pair<int, int>> loop_and_dirs;  // curve -> (loop, mask)
    std::vector<int> seams_in_loop(loops.size(), 0);
    for (size_t l = 0; l < loops.size(); ++l) {
      for (const LoopUse& use : loops[l].uses) {
        auto [it, inserted] =
            loop_and_dirs.try_emplace(use.curve, static_cast<int>(l), 0);
        const int bit = use.reversed ? 2 : 1;
        const int tag = brep.curves[static_cast<size_t>(use.curve)].tag;
        if (it->second.first != static_cast<int>(l)) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "face tag %d: curve tag %d appears in two boundary loops", face.tag, tag));
        }
        if ((it->second.second & bit) != 0) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "face tag %d: curve tag %d is used twice in the same direction", face.tag, tag));
        }
        it->second.second |= bit;
        if (it->second.second == 3) {
          ++seams_in_loop[l];
          ++param.num_seams;
        }
      }
    }
    for (size_t l = 0; l < loops.size(); ++l) {
      if (seams_in_loop[l] == 0) continue;
      if (outer >= 0) {
        return absl::UnimplementedError(absl::StrFormat(
            "face tag %d has seam curves in two boundary loops", face.tag));
      }
      outer = static_cast<int>(l);
    }
    if (outer < 0) {
      outer = 0;
      for (size_t l = 1; l < loops.size(); ++l) {
        if (loops[l].length > loops[static_cast<size_t>(outer)].length) outer = static_cast<int>(l);
      }
    }
  }
  param.num_holes = param.num_loops - 1;
  param.outer_loop = loops[static_cast<size_t>(outer)].loop;

  // Every loop point must be a facet point.
  for (const LoopPath& path : loops) {
    for (int32_t p : path.points) {
      if (!local_of.contains(p)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face tag %d, loop %d: boundary point tag %d is not a point of any facet of the face",
            face.tag, path.loop, brep.point_tags[static_cast<size_t>(p)]));
      }
    }
  }

  const LoopPath& out = loops[static_cast<size_t>(outer)];
  const int n = static_cast<int>(out.points.size());
  auto base = [&](int32_t point) { return local_of.find(point)->second; };

  // Orientation of the outer loop relative to the facets: is the face on the left of it (the
  // facet beside a boundary edge traverses it in the loop's direction)?
  bool face_on_left = true;
  for (int k = 0; k < n; ++k) {
    const int32_t a = base(out.points[static_cast<size_t>(k)]);
    const int32_t b = base(out.points[static_cast<size_t>((k + 1) % n)]);
    const bool fwd = HasDirectedEdge(vc, param.facets, a, b);
    const bool bwd = HasDirectedEdge(vc, param.facets, b, a);
    if (fwd != bwd) {
      face_on_left = fwd;
      break;
    }
  }

  // Local vertex of every outer position; points met more than once (seam points, seam ends)
  // get one local vertex per occurrence, and each facet corner at such a point is given the copy
  // of the wedge of facets it belongs to (flood fill around the point, not crossing loop edges).
  std::vector<int32_t> out_local(static_cast<size_t>(n), -1);
  {
    absl::flat_hash_map<int32_t, std::vector<int>> occurrences;
    for (int k = 0; k < n; ++k) occurrences[out.points[static_cast<size_t>(k)]].push_back(k);
    std::vector<std::pair<size_t, int32_t>> corner_copies;  // (facet*3+corner, local vertex)
    for (int first = 0; first < n; ++first) {
      if (out_local[static_cast<size_t>(first)] >= 0) continue;  // handled with an earlier copy
      const int32_t point = out.points[static_cast<size_t>(first)];
      const std::vector<int>& occ = occurrences.find(point)->second;
      const int32_t b = base(point);
      if (occ.size() == 1) {
        out_local[static_cast<size_t>(occ[0])] = b;
        continue;
      }
      const int32_t begin = vc.offset[static_cast<size_t>(b)];
      const int32_t end = vc.offset[static_cast<size_t>(b) + 1];
      std::vector<int32_t> copy_of(static_cast<size_t>(end - begin), -1);
      absl::flat_hash_set<int32_t> cut;  // neighbours along loop edges at this point
      for (int k : occ) {
        cut.insert(base(out.points[static_cast<size_t>((k + 1) % n)]));
        cut.insert(base(out.points[static_cast<size_t>((k + n - 1) % n)]));
      }
      for (size_t o = 0; o < occ.size(); ++o) {
        const int k = occ[o];
        int32_t copy = b;
        if (o > 0) {
          copy = static_cast<int32_t>(param.points.size());
          param.points.push_back(point);
        }
        out_local[static_cast<size_t>(k)] = copy;
        const int32_t next = base(out.points[static_cast<size_t>((k + 1) % n)]);
        int32_t seed = -1;
        for (int32_t i = begin; i < end && seed < 0; ++i) {
          const auto [t, c] = vc.list[static_cast<size_t>(i)];
          const auto& f = param.facets[static_cast<size_t>(t)];
          if (f[static_cast<size_t>((c + (face_on_left ? 1 : 2)) % 3)] == next) seed = i - begin;
        }
        if (seed < 0) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "face tag %d: no facet beside the boundary edge from point tag %d to point tag %d",
              face.tag, brep.point_tags[static_cast<size_t>(point)],
              brep.point_tags[static_cast<size_t>(param.points[static_cast<size_t>(next)])]));
        }
        std::vector<int32_t> stack = {seed};
        copy_of[static_cast<size_t>(seed)] = copy;
        while (!stack.empty()) {
          const int32_t cur = stack.back();
          stack.pop_back();
          const auto [t, c] = vc.list[static_cast<size_t>(begin + cur)];
          const auto& f = param.facets[static_cast<size_t>(t)];
          for (int side = 1; side <= 2; ++side) {
            const int32_t x = f[static_cast<size_t>((c + side) % 3)];
            if (cut.contains(x)) continue;
            for (int32_t i = begin; i < end; ++i) {
              const auto [t2, c2] = vc.list[static_cast<size_t>(i)];
              if (t2 == t) continue;
              const auto& f2 = param.facets[static_cast<size_t>(t2)];
              if (f2[static_cast<size_t>((c2 + 1) % 3)] != x && f2[static_cast<size_t>((c2 + 2) % 3)] != x) {
                continue;
              }
              int32_t& assigned = copy_of[static_cast<size_t>(i - begin)];
              if (assigned == copy) continue;
              if (assigned >= 0) {
                return absl::InvalidArgumentError(absl::StrFormat(
                    "face tag %d: the facets around seam point tag %d are not separated by the "
                    "seam (facet %d)",
                    face.tag, brep.point_tags[static_cast<size_t>(point)], t2));
              }
              assigned = copy;
              stack.push_back(i - begin);
            }
          }
        }
      }
      for (int32_t i = begin; i < end; ++i) {
        const auto [t, c] = vc.list[static_cast<size_t>(i)];
        const int32_t copy = copy_of[static_cast<size_t>(i - begin)];
        if (copy < 0) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "face tag %d: facet %d at boundary point tag %d is not reached from the boundary "
              "(non-manifold facets)",
              face.tag, t, brep.point_tags[static_cast<size_t>(point)]));
        }
        corner_copies.emplace_back(static_cast<size_t>(t) * 3 + static_cast<size_t>(c), copy);
      }
    }
    for (const auto& [corner, copy] : corner_copies) {
      param.facets[corner / 3][corner % 3] = copy;
    }
  }
  const int num_local = static_cast<int>(param.points.size());

  // Curve uses → local vertices per polyline point.
  std::vector<std::vector<int32_t>> loop_local(loops.size());
  for (size_t l = 0; l < loops.size(); ++l) {
    if (static_cast<int>(l) == outer) {
      loop_local[l] = out_local;
    } else {
      for (int32_t p : loops[l].points) loop_local[l].push_back(base(p));
    }
  }
  param.on_boundary.assign(static_cast<size_t>(num_local), false);
  for (size_t l = 0; l < loops.size(); ++l) {
    const int nl = static_cast<int>(loops[l].points.size());
    for (int32_t v : loop_local[l]) param.on_boundary[static_cast<size_t>(v)] = true;
    for (const LoopUse& use : loops[l].uses) {
      FaceCurveUse fu;
      fu.curve = use.curve;
      fu.reversed = use.reversed;
      fu.loop = loops[l].loop;
      fu.vertices.assign(static_cast<size_t>(use.count) + 1, -1);
      for (int i = 0; i <= use.count; ++i) {
        const int32_t v = loop_local[l][static_cast<size_t>((use.start + i) % nl)];
        fu.vertices[static_cast<size_t>(use.reversed ? use.count - i : i)] = v;
      }
      param.curve_uses.push_back(std::move(fu));
    }
  }

  // Corners of the outer polygon.
  std::vector<int> corners;
  const double corner_cos = std::cos(options.corner_angle_deg * std::numbers::pi / 180.0);
  auto xyz = [&](int32_t point) -> const Vec3& { return brep.points[static_cast<size_t>(point)]; };
  for (const LoopUse& use : out.uses) {
    const int k = use.start;
    const Vec3 d_in = xyz(out.points[static_cast<size_t>(k)]) -
                      xyz(out.points[static_cast<size_t>((k + n - 1) % n)]);
    const Vec3 d_out = xyz(out.points[static_cast<size_t>((k + 1) % n)]) -
                       xyz(out.points[static_cast<size_t>(k)]);
    const double norms = d_in.norm() * d_out.norm();
    if (norms > 0.0 && d_in.dot(d_out) < corner_cos * norms) corners.push_back(k);
  }

  // Signed turn of the boundary within the face at each corner (positive = convex), about the
  // area-weighted facet normal at the corner point; the polygon for 3 or ≥ 5 corners uses it.
  std::vector<double> corner_turns;
  for (int k : corners) {
    const int32_t point = out.points[static_cast<size_t>(k)];
    const int32_t b = base(point);
    Vec3 normal = Vec3::Zero();
    for (int32_t i = vc.offset[static_cast<size_t>(b)]; i < vc.offset[static_cast<size_t>(b) + 1];
         ++i) {
      const auto& f = face.facets[static_cast<size_t>(vc.list[static_cast<size_t>(i)].first)];
      normal += (xyz(f[1]) - xyz(f[0])).cross(xyz(f[2]) - xyz(f[0]));
    }
    const Vec3 d_in = xyz(point) - xyz(out.points[static_cast<size_t>((k + n - 1) % n)]);
    const Vec3 d_out = xyz(out.points[static_cast<size_t>((k + 1) % n)]) - xyz(point);
    const double turn = std::atan2(normal.normalized().dot(d_in.cross(d_out)), d_in.dot(d_out));
    corner_turns.push_back(face_on_left ? turn : -turn);
  }

  // Dividing edges: facet edges between two outer-loop positions that are not loop neighbours.
  std::vector<std::pair<int, int>> dividing;
  {
    std::vector<int32_t> position_of(static_cast<size_t>(num_local), -1);
    for (int k = 0; k < n; ++k) position_of[static_cast<size_t>(out_local[static_cast<size_t>(k)])] = k;
    for (const auto& f : param.facets) {
      for (int e = 0; e < 3; ++e) {
        const int pa = position_of[static_cast<size_t>(f[static_cast<size_t>(e)])];
        const int pb = position_of[static_cast<size_t>(f[static_cast<size_t>((e + 1) % 3)])];
        if (pa < 0 || pb < 0) continue;
        const int gap = (pb - pa + n) % n;
        if (gap == 1 || gap == n - 1) continue;  // a boundary edge
        dividing.emplace_back(pa, pb);
      }
    }
  }
  // The boundary polygon for a corner set; sides carrying a dividing edge are bowed outward.
  struct Candidate {
    std::vector<int> corners;
    std::vector<Vec2> polygon;
    int bowed = 0;
  };
  auto make_candidate = [&](std::vector<int> set, const std::vector<double>* turns) {
    Candidate c;
    c.corners = std::move(set);
    std::vector<bool> bow(c.corners.size(), false);
    if (BoundaryShapeFor(static_cast<int>(c.corners.size())) != BoundaryShape::kCircle) {
      for (const auto& [pa, pb] : dividing) {
        const int side = CommonSide(pa, pb, n, c.corners);
        if (side >= 0) bow[static_cast<size_t>(side)] = true;
      }
    }
    c.bowed = static_cast<int>(std::count(bow.begin(), bow.end(), true));
    c.polygon = LayoutBoundaryPolygon(out.arc, out.length, c.corners, bow, options.side_sagitta,
                                      turns);
    return c;
  };
  std::vector<Candidate> candidates;
  candidates.push_back(make_candidate(corners, nullptr));
  if (options.choose_polygon && corners.size() >= 3) {
    candidates.push_back(make_candidate(corners, &corner_turns));
    if (corners.size() >= 5) {
      // The four sharpest convex corners as a rectangle (long thin faces with extra vertices).
      std::vector<int> order(corners.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return corner_turns[static_cast<size_t>(a)] > corner_turns[static_cast<size_t>(b)];
      });
      std::vector<int> four;
      for (int i = 0; i < 4; ++i) four.push_back(corners[static_cast<size_t>(order[static_cast<size_t>(i)])]);
      std::sort(four.begin(), four.end());
      candidates.push_back(make_candidate(four, nullptr));
    }
  }
  const int num_candidates = static_cast<int>(candidates.size());

  // Extended vertex set: local vertices, then one virtual vertex per hole loop.
  std::vector<int> holes;
  for (size_t l = 0; l < loops.size(); ++l) {
    if (static_cast<int>(l) != outer) holes.push_back(static_cast<int>(l));
  }
  const int num_ext = num_local + static_cast<int>(holes.size());
  std::vector<Vec3> x(static_cast<size_t>(num_ext));
  for (int v = 0; v < num_local; ++v) {
    x[static_cast<size_t>(v)] = xyz(param.points[static_cast<size_t>(v)]);
  }
  std::vector<std::array<int32_t, 3>> virtual_facets;
  for (size_t h = 0; h < holes.size(); ++h) {
    const auto& ll = loop_local[static_cast<size_t>(holes[h])];
    const int32_t c = num_local + static_cast<int32_t>(h);
    Vec3 centroid = Vec3::Zero();
    for (int32_t v : ll) centroid += x[static_cast<size_t>(v)];
    x[static_cast<size_t>(c)] = centroid / static_cast<double>(ll.size());
    for (size_t k = 0; k < ll.size(); ++k) {
      virtual_facets.push_back({ll[k], ll[(k + 1) % ll.size()], c});
    }
  }

  // Boundary vertices are fixed on the polygon; the others (and the virtual ones) are unknowns.
  // The matrix does not depend on the polygon, so every candidate polygon is one more pair of
  // right-hand sides of the same factorisation.
  std::vector<int32_t> free_index(static_cast<size_t>(num_ext), -1);
  std::vector<int32_t> position_of(static_cast<size_t>(num_ext), -1);
  for (int k = 0; k < n; ++k) position_of[static_cast<size_t>(out_local[static_cast<size_t>(k)])] = k;
  int num_free = 0;
  for (int v = 0; v < num_ext; ++v) {
    if (position_of[static_cast<size_t>(v)] < 0) free_index[static_cast<size_t>(v)] = num_free++;
  }
  Eigen::MatrixXd sol;
  if (num_free > 0) {
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(static_cast<size_t>(6 * num_free + 3 * n));
    struct BoundaryTerm {
      int32_t row;
      int32_t position;
      double weight;
    };
    std::vector<BoundaryTerm> boundary_terms;
    Eigen::VectorXd diag = Eigen::VectorXd::Zero(num_free);
    auto add = [&](int32_t i, int32_t j, double w) {
      const int32_t fi = free_index[static_cast<size_t>(i)];
      diag[fi] += w;
      const int32_t fj = free_index[static_cast<size_t>(j)];
      if (fj >= 0) {
        triplets.emplace_back(fi, fj, -w);
      } else {
        boundary_terms.push_back({fi, position_of[static_cast<size_t>(j)], w});
      }
    };
    const double min_length = 1e-12 * out.length;
    auto add_triangle = [&](const std::array<int32_t, 3>& f) {
      for (int k = 0; k < 3; ++k) {
        const int32_t i = f[static_cast<size_t>(k)];
        if (free_index[static_cast<size_t>(i)] < 0) continue;
        const int32_t j = f[static_cast<size_t>((k + 1) % 3)];
        const int32_t m = f[static_cast<size_t>((k + 2) % 3)];
        if (options.weights == ParamWeights::kUniform || i >= num_local) {
          add(i, j, 0.5);
          add(i, m, 0.5);
          continue;
        }
        const Vec3 e1 = x[static_cast<size_t>(j)] - x[static_cast<size_t>(i)];
        const Vec3 e2 = x[static_cast<size_t>(m)] - x[static_cast<size_t>(i)];
        const double tan_half = std::max(TanHalfAngle(e1, e2), 1e-12);
        add(i, j, tan_half / std::max(e1.norm(), min_length));
        add(i, m, tan_half / std::max(e2.norm(), min_length));
      }
    };
    for (const auto& f : param.facets) add_triangle(f);
    for (const auto& f : virtual_facets) add_triangle(f);
    for (int i = 0; i < num_free; ++i) {
      if (!(diag[i] > 0.0) || !std::isfinite(diag[i])) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face tag %d: vertex without valid neighbour weights (degenerate facets?)", face.tag));
      }
      triplets.emplace_back(i, i, diag[i]);
    }
    Eigen::SparseMatrix<double> a(num_free, num_free);
    a.setFromTriplets(triplets.begin(), triplets.end());
    const Eigen::VectorXd inv = diag.cwiseInverse();
    a = inv.asDiagonal() * a;
    a.makeCompressed();
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(num_free, 2 * num_candidates);
    for (const BoundaryTerm& term : boundary_terms) {
      for (int c = 0; c < num_candidates; ++c) {
        const Vec2& q = candidates[static_cast<size_t>(c)].polygon[static_cast<size_t>(term.position)];
        rhs(term.row, 2 * c) += term.weight * inv[term.row] * q.x();
        rhs(term.row, 2 * c + 1) += term.weight * inv[term.row] * q.y();
      }
    }
    absl::StatusOr<Eigen::MatrixXd> solved = SolveSparse(a, rhs, options.superlu_min_unknowns);
    if (!solved.ok()) {
      return absl::InternalError(
          absl::StrFormat("face tag %d: %s", face.tag, solved.status().message()));
    }
    sol = *std::move(solved);
  }

  // uv of each candidate, counter-clockwise (mirrored in u within its range if the loop ran the
  // other way); keep the first bijective one of lowest mean distortion.
  int chosen = -1;
  FaceParametrization trial = param;
  for (int c = 0; c < num_candidates; ++c) {
    trial.uv.assign(static_cast<size_t>(num_local), Vec2::Zero());
    for (int v = 0; v < num_local; ++v) {
      const int32_t fi = free_index[static_cast<size_t>(v)];
      trial.uv[static_cast<size_t>(v)] =
          fi >= 0 ? Vec2(sol(fi, 2 * c), sol(fi, 2 * c + 1))
                  : candidates[static_cast<size_t>(c)].polygon[static_cast<size_t>(
                        position_of[static_cast<size_t>(v)])];
    }
    double signed_area = 0.0;
    for (size_t t = 0; t < trial.facets.size(); ++t) {
      signed_area += FacetUvArea(trial, static_cast<int>(t));
    }
    if (signed_area < 0.0) {
      double lo = trial.uv[0].x(), hi = trial.uv[0].x();
      for (const Vec2& p : trial.uv) {
        lo = std::min(lo, p.x());
        hi = std::max(hi, p.x());
      }
      for (Vec2& p : trial.uv) p.x() = lo + hi - p.x();
    }
    trial.quality = ComputeParamQuality(trial, brep);
    const bool better =
        chosen < 0 ||
        (trial.quality.bijective && !param.quality.bijective) ||
        (trial.quality.bijective == param.quality.bijective &&
         trial.quality.mean_distortion < param.quality.mean_distortion);
    if (better) {
      chosen = c;
      param.uv = trial.uv;
      param.quality = trial.quality;
    }
  }
  param.num_corners = static_cast<int>(candidates[static_cast<size_t>(chosen)].corners.size());
  param.bowed_sides = candidates[static_cast<size_t>(chosen)].bowed;

  if (!param.quality.bijective && options.require_bijective) {
    const int32_t t = param.quality.worst_area_facet;
    const auto& f = face.facets[static_cast<size_t>(std::max(t, 0))];
    return absl::FailedPreconditionError(absl::StrFormat(
        "face tag %d: parametrisation is not bijective; facet %d (point tags %d %d %d) has uv "
        "area %g",
        face.tag, t, brep.point_tags[static_cast<size_t>(f[0])],
        brep.point_tags[static_cast<size_t>(f[1])], brep.point_tags[static_cast<size_t>(f[2])],
        param.quality.min_facet_uv_area));
  }
  return param;
}

absl::StatusOr<std::vector<FaceParametrization>> ParametrizeAllFaces(
    const Brep& brep, const ParamOptions& options, const CancellationToken* cancel) {
  const int num_faces = static_cast<int>(brep.faces.size());
  std::vector<absl::StatusOr<FaceParametrization>> results(
      static_cast<size_t>(num_faces), absl::CancelledError("parametrisation cancelled"));
  tbb::parallel_for(tbb::blocked_range<int>(0, num_faces, 1),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int f = range.begin(); f != range.end(); ++f) {
                        if (IsCancelled(cancel)) return;
                        results[static_cast<size_t>(f)] = ParametrizeFace(brep, f, options);
                      }
                    });
  if (IsCancelled(cancel)) return absl::CancelledError("parametrisation cancelled");
  std::vector<FaceParametrization> params;
  params.reserve(results.size());
  for (auto& r : results) {
    if (!r.ok()) return std::move(r).status();
    params.push_back(*std::move(r));
  }
  return params;
}

}  // namespace shellsmooth
