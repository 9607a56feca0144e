// Benchmark of the quality report (docs/benchmarks.md; not a ctest test): prints the time of
// EvaluateMesh on a synthetic ~70k-element quad-dominant mesh without geometry (target
// <= 50 ms), and of ComputeReferenceNormals / EvaluateMesh with a synthetic ~290k-facet
// geometry and a ~50k-element mesh (target well under 1 s).
//
// Usage: quality_bench [repetitions [case_dir...]]   (default 10 repetitions; the best and
// median wall-clock times and the best CPU time are printed). With the MSH reader built in
// (QUALITY_BENCH_REAL_DATA), each case_dir (holding geometry.msh[.gz] and mesh.msh[.gz], e.g.
// tests/data/casting_ribs_large) is timed too.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/brep/brep.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/quality_report.h"
#include "core/quality/reference_normals.h"

#ifdef QUALITY_BENCH_REAL_DATA
#include "core/brep/brep_builder.h"
#include "core/io/msh_reader.h"
#include "core/mesh/mesh_builder.h"
#include "tests/common/test_data.h"
#endif

#if __has_include(<tbb/global_control.h>)
#include <tbb/global_control.h>
#define QUALITY_BENCH_HAVE_TBB 1
#endif

namespace shellsmooth::quality {
namespace {

double Height(double x, double y) { return 3.0 * std::sin(x / 20.0) * std::cos(y / 25.0); }

// faces_per_axis² faces over [0, size]²; the face of a point is its block.
int FaceOf(double x, double y, double size, int faces_per_axis) {
  auto block = [&](double t) {
    return std::clamp(static_cast<int>(t / size * faces_per_axis), 0, faces_per_axis - 1);
  };
  return 1 + block(x) + faces_per_axis * block(y);
}

// n×n cells over [0, size]² with jittered interior nodes; every `split`-th cell (0: none) is
// two triangles instead of a quad.
ShellMesh GridMesh(int n, double size, int split, int faces_per_axis, unsigned seed) {
  ShellMesh mesh;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  const double h = size / n;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const bool interior = i > 0 && j > 0 && i < n && j < n;
      const double x = (i + (interior ? jitter(rng) : 0.0)) * h;
      const double y = (j + (interior ? jitter(rng) : 0.0)) * h;
      mesh.xyz.emplace_back(x, y, Height(x, y));
      mesh.node_tags.push_back(static_cast<int64_t>(mesh.xyz.size()));
      mesh.classification.push_back({EntityDim::kFace, 1});
    }
  }
  auto node = [n](int i, int j) { return static_cast<int32_t>(j * (n + 1) + i); };
  int64_t tag = 1;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int face = FaceOf((i + 0.5) * h, (j + 0.5) * h, size, faces_per_axis);
      const int32_t a = node(i, j), b = node(i + 1, j), c = node(i + 1, j + 1), d = node(i, j + 1);
      if (split > 0 && (i + j * n) % split == 0) {
        mesh.element_nodes.push_back({a, b, c, -1});
        mesh.element_nodes.push_back({a, c, d, -1});
        mesh.element_tags.push_back(tag++);
        mesh.element_tags.push_back(tag++);
        mesh.element_face.push_back(face);
        mesh.element_face.push_back(face);
      } else {
        mesh.element_nodes.push_back({a, b, c, d});
        mesh.element_tags.push_back(tag++);
        mesh.element_face.push_back(face);
      }
    }
  }
  return mesh;
}

// n×n cells, two facets each, over [0, size]², shared points, split into faces by block.
Brep GridGeometry(int n, double size, int faces_per_axis) {
  Brep brep;
  const double h = size / n;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      brep.points.emplace_back(i * h, j * h, Height(i * h, j * h));
      brep.point_tags.push_back(static_cast<int64_t>(brep.points.size()));
    }
  }
  for (int f = 0; f < faces_per_axis * faces_per_axis; ++f) {
    BrepFace face;
    face.tag = f + 1;
    brep.face_index[face.tag] = f;
    brep.faces.push_back(std::move(face));
  }
  auto point = [n](int i, int j) { return static_cast<int32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int face = FaceOf((i + 0.5) * h, (j + 0.5) * h, size, faces_per_axis);
      std::vector<std::array<int32_t, 3>>& facets = brep.faces[face - 1].facets;
      facets.push_back({point(i, j), point(i + 1, j), point(i + 1, j + 1)});
      facets.push_back({point(i, j), point(i + 1, j + 1), point(i, j + 1)});
    }
  }
  return brep;
}

// Wall-clock best and median, and the best process CPU time (all threads): on a loaded machine
// the single-thread CPU time is the figure that does not depend on the other processes.
struct Timing {
  double best_ms = 0.0, median_ms = 0.0, best_cpu_ms = 0.0;
};

double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

Timing Time(int repetitions, const std::function<void()>& fn) {
  std::vector<double> ms, cpu;
  for (int r = 0; r < repetitions; ++r) {
    const double c0 = CpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(CpuMs() - c0);
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  if (ms.empty()) return {};
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  return {ms.front(), ms[ms.size() / 2], cpu.front()};
}

void Check(const absl::Status& status) {
  if (!status.ok()) {
    std::fprintf(stderr, "quality_bench: %s\n", std::string(status.message()).c_str());
    std::exit(1);
  }
}

void RunAll(int repetitions, const char* label) {
  std::printf("== %s\n", label);
  const ShellMesh mesh70k = GridMesh(256, 256.0, 16, 1, 1);
  const Thresholds thresholds;
  const Timing no_geometry = Time(repetitions, [&] {
    Check(EvaluateMesh(mesh70k, nullptr, thresholds).status());
  });
  std::printf("EvaluateMesh, no geometry, %d elements: best %.2f ms, median %.2f ms, "
              "CPU %.2f ms\n",
              mesh70k.NumElements(), no_geometry.best_ms, no_geometry.median_ms,
              no_geometry.best_cpu_ms);

  for (int faces_per_axis : {1, 8}) {
    const Brep geometry = GridGeometry(381, 256.0, faces_per_axis);
    size_t facets = 0;
    for (const BrepFace& f : geometry.faces) facets += f.facets.size();
    const ShellMesh mesh50k = GridMesh(224, 256.0, 0, faces_per_axis, 2);
    const Timing normals = Time(repetitions, [&] {
      Check(ComputeReferenceNormals(mesh50k, geometry).status());
    });
    const Timing with_geometry = Time(repetitions, [&] {
      Check(EvaluateMesh(mesh50k, &geometry, thresholds).status());
    });
    absl::StatusOr<MeshQuality> q = EvaluateMesh(mesh50k, &geometry, thresholds);
    Check(q.status());
    std::printf(
        "%zu faces, %zu facets, %d elements: ComputeReferenceNormals best %.2f ms, median "
        "%.2f ms, CPU %.2f ms; EvaluateMesh with geometry best %.2f ms, median %.2f ms, CPU "
        "%.2f ms; inverted %d\n",
        geometry.faces.size(), facets, mesh50k.NumElements(), normals.best_ms,
        normals.median_ms, normals.best_cpu_ms, with_geometry.best_ms, with_geometry.median_ms,
        with_geometry.best_cpu_ms, q->report.inverted.value_or(-1));
  }
}

#ifdef QUALITY_BENCH_REAL_DATA
void RunCase(int repetitions, const std::string& dir) {
  absl::StatusOr<MshDocument> geometry_doc = ReadMshFile(shellsmooth::testing::CaseGeometry(dir));
  Check(geometry_doc.status());
  absl::StatusOr<Brep> geometry = BuildBrep(*geometry_doc, "geometry.msh");
  Check(geometry.status());
  absl::StatusOr<MshDocument> mesh_doc = ReadMshFile(shellsmooth::testing::CaseMesh(dir));
  Check(mesh_doc.status());
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(*mesh_doc, "mesh.msh");
  Check(mesh.status());
  size_t facets = 0;
  for (const BrepFace& f : geometry->faces) facets += f.facets.size();
  const Thresholds thresholds;
  const Timing normals = Time(repetitions, [&] {
    Check(ComputeReferenceNormals(*mesh, *geometry).status());
  });
  const Timing with_geometry = Time(repetitions, [&] {
    Check(EvaluateMesh(*mesh, &*geometry, thresholds).status());
  });
  const Timing no_geometry = Time(repetitions, [&] {
    Check(EvaluateMesh(*mesh, nullptr, thresholds).status());
  });
  std::printf(
      "%s: %zu faces, %zu facets, %d elements: ComputeReferenceNormals best %.2f ms, median "
      "%.2f ms, CPU %.2f ms; EvaluateMesh with geometry best %.2f ms, median %.2f ms, CPU "
      "%.2f ms; without geometry best %.2f ms, CPU %.2f ms\n",
      dir.c_str(), geometry->faces.size(), facets, mesh->NumElements(), normals.best_ms,
      normals.median_ms, normals.best_cpu_ms, with_geometry.best_ms, with_geometry.median_ms,
      with_geometry.best_cpu_ms, no_geometry.best_ms, no_geometry.best_cpu_ms);
}
#endif

void RunAllWithCases(int repetitions, const char* label, int argc, char** argv) {
  RunAll(repetitions, label);
#ifdef QUALITY_BENCH_REAL_DATA
  for (int i = 2; i < argc; ++i) RunCase(repetitions, argv[i]);
#else
  if (argc > 2) std::printf("(built without the MSH reader: case folders ignored)\n");
  (void)argv;
#endif
}

}  // namespace
}  // namespace shellsmooth::quality

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
#ifdef QUALITY_BENCH_HAVE_TBB
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    shellsmooth::quality::RunAllWithCases(repetitions, "1 thread", argc, argv);
  }
#endif
  shellsmooth::quality::RunAllWithCases(repetitions, "default threads", argc, argv);
  return 0;
}
