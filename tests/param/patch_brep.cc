#include "tests/param/patch_brep.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_format.h"

namespace shellsmooth::testing {
namespace {

uint64_t Key(int32_t a, int32_t b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

int AddVertex(Brep& brep, int32_t point) {
  const int index = static_cast<int>(brep.vertices.size());
  brep.vertices.push_back({index + 1, point});
  brep.vertex_index[index + 1] = index;
  return index;
}

int AddCurve(Brep& brep, std::vector<int32_t> polyline, int start, int end, CurveKind kind) {
  const int index = static_cast<int>(brep.curves.size());
  BrepCurve curve;
  curve.tag = index + 1;
  curve.polyline = std::move(polyline);
  curve.start_vertex = start;
  curve.end_vertex = end;
  curve.closed = start == end;
  curve.kind = kind;
  curve.faces = {0};
  brep.curves.push_back(std::move(curve));
  brep.curve_index[index + 1] = index;
  return index;
}

void SetPoints(Brep& brep, const std::vector<Vec3>& points) {
  brep.points = points;
  brep.point_tags.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) brep.point_tags[i] = static_cast<int64_t>(i) + 1;
}

}  // namespace

absl::StatusOr<Brep> BrepFromPatch(const PatchSpec& spec) {
  Brep brep;
  SetPoints(brep, spec.points);
  absl::flat_hash_set<uint64_t> directed;
  for (const auto& t : spec.triangles) {
    for (int k = 0; k < 3; ++k) directed.insert(Key(t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]));
  }
  absl::flat_hash_map<int32_t, int32_t> next;
  std::vector<int32_t> starts;
  for (const auto& t : spec.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      if (directed.contains(Key(b, a))) continue;
      if (!next.try_emplace(a, b).second) {
        return absl::InvalidArgumentError(
            absl::StrFormat("patch point %d has two outgoing open edges", a));
      }
      starts.push_back(a);
    }
  }
  std::vector<std::vector<int32_t>> cycles;
  absl::flat_hash_set<int32_t> visited;
  for (int32_t s : starts) {
    if (visited.contains(s)) continue;
    std::vector<int32_t> cycle;
    for (int32_t p = s; !visited.contains(p); p = next.at(p)) {
      visited.insert(p);
      cycle.push_back(p);
    }
    cycles.push_back(std::move(cycle));
  }
  auto length = [&](const std::vector<int32_t>& c) {
    double l = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      l += (spec.points[static_cast<size_t>(c[(i + 1) % c.size()])] -
            spec.points[static_cast<size_t>(c[i])])
               .norm();
    }
    return l;
  };
  std::stable_sort(cycles.begin(), cycles.end(),
                   [&](const auto& a, const auto& b) { return length(a) > length(b); });

  BrepFace face;
  face.tag = 1;
  face.facets = spec.triangles;
  absl::flat_hash_set<int32_t> vertex_set(spec.vertex_points.begin(), spec.vertex_points.end());
  absl::flat_hash_map<int32_t, int> vertex_of;
  for (std::vector<int32_t>& cycle : cycles) {
    std::vector<size_t> at;
    for (size_t i = 0; i < cycle.size(); ++i) {
      if (vertex_set.contains(cycle[i])) at.push_back(i);
    }
    if (at.empty()) at.push_back(0);
    std::rotate(cycle.begin(), cycle.begin() + static_cast<std::ptrdiff_t>(at[0]), cycle.end());
    const size_t shift = at[0];
    for (size_t& i : at) i -= shift;
    std::vector<CurveUse> loop;
    for (size_t v = 0; v < at.size(); ++v) {
      const size_t from = at[v];
      const size_t to = v + 1 < at.size() ? at[v + 1] : cycle.size();
      std::vector<int32_t> polyline;
      for (size_t i = from; i <= to; ++i) polyline.push_back(cycle[i % cycle.size()]);
      auto vertex = [&](int32_t p) {
        auto it = vertex_of.find(p);
        if (it != vertex_of.end()) return it->second;
        const int index = AddVertex(brep, p);
        vertex_of[p] = index;
        return index;
      };
      const int start = vertex(polyline.front());
      const int end = vertex(polyline.back());
      loop.push_back({AddCurve(brep, std::move(polyline), start, end, CurveKind::kFree), false});
    }
    if (spec.reverse_loops) {
      std::reverse(loop.begin(), loop.end());
      for (CurveUse& use : loop) use.reversed = true;
    }
    face.loops.push_back(std::move(loop));
  }
  brep.faces.push_back(std::move(face));
  brep.face_index[1] = 0;
  return brep;
}

PatchSpec GridPatch(int nu, int nv, const std::function<Vec3(double, double)>& map) {
  return GridPatchWithHoles(nu, nv, map, [](int, int) { return true; });
}

PatchSpec GridPatchWithHoles(int nu, int nv, const std::function<Vec3(double, double)>& map,
                             const std::function<bool(int, int)>& keep) {
  PatchSpec spec;
  auto id = [&](int i, int j) { return static_cast<int32_t>(j * (nu + 1) + i); };
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      spec.points.push_back(map(static_cast<double>(i) / nu, static_cast<double>(j) / nv));
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      if (!keep(i, j)) continue;
      if ((i + j) % 2 == 0) {
        spec.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        spec.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        spec.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        spec.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  }
  spec.vertex_points = {id(0, 0), id(nu, 0), id(nu, nv), id(0, nv)};
  return spec;
}

Brep PipeWithSeam(double radius, double length, int nu, int nv) {
  Brep brep;
  std::vector<Vec3> points;
  auto id = [&](int i, int j) { return static_cast<int32_t>(j * nu + (i % nu)); };
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / nu;
      points.emplace_back(radius * std::cos(phi), radius * std::sin(phi),
                          length * static_cast<double>(j) / nv);
    }
  }
  SetPoints(brep, points);
  BrepFace face;
  face.tag = 1;
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      face.facets.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      face.facets.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  const int v_bottom = AddVertex(brep, id(0, 0));
  const int v_top = AddVertex(brep, id(0, nv));
  std::vector<int32_t> bottom, top, seam;
  for (int i = 0; i <= nu; ++i) {
    bottom.push_back(id(i, 0));
    top.push_back(id(i, nv));
  }
  for (int j = 0; j <= nv; ++j) seam.push_back(id(0, j));
  const int c_bottom = AddCurve(brep, bottom, v_bottom, v_bottom, CurveKind::kFree);
  const int c_seam = AddCurve(brep, seam, v_bottom, v_top, CurveKind::kSeam);
  const int c_top = AddCurve(brep, top, v_top, v_top, CurveKind::kFree);
  face.loops = {{{c_bottom, false}, {c_seam, false}, {c_top, true}, {c_seam, true}}};
  brep.faces.push_back(std::move(face));
  brep.face_index[1] = 0;
  return brep;
}

}  // namespace shellsmooth::testing
