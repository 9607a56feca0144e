// shellsmooth-bench [DATA_DIR]: global smoothing of every case (folders with geometry.msh[.gz]
// and mesh.msh[.gz]; default: the bundled tests/data) in both schemes, printing the paper's
// Table 2 columns (n_edge, n_face, t_init incl. parse, t_edge, t_face, t_proj, t_total,
// seconds), distortion before / after (min, mean, count below the 0.3 threshold) and the
// per-node rate against the paper's body panel 1 (22.65 s for 61,592 smoothed nodes).
//
// shellsmooth-bench --subdivide K [--stage global|both] [--write-input MESH.msh] CASE_DIR: the
// scale run (--write-input: the subdivided, displaced mesh as it is smoothed, for the CLI). The
// case's mesh subdivided K times (4^K × the elements, tests/bench/mesh_subdivision.h), its nodes
// displaced by 0.3 of the way to a neighbour, then smoothed with the default options of the stage
// (default both): one line with the elements, the times (subdivision, smoothing per stage), µs per
// element, the failing counts of distortion and taper and the inverted count before / after, and
// the process's peak RSS and RSS per element. One level per process, so that the peak is the
// level's.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/pipeline/smooth_mesh.h"
#include "tests/bench/mesh_subdivision.h"
#include "tests/common/test_data.h"

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr double kPaperSeconds = 22.65;
constexpr double kPaperNodes = 61592.0;

const shellsmooth::quality::MetricSummary& Distortion(
    const shellsmooth::quality::QualityReport& r) {
  return r.metrics[static_cast<size_t>(shellsmooth::quality::Metric::kDistortion)];
}

const shellsmooth::quality::MetricSummary& Summary(const shellsmooth::quality::QualityReport& r,
                                                   shellsmooth::quality::Metric m) {
  return r.metrics[static_cast<size_t>(m)];
}

double PeakRssMiB() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss: KiB on Linux
}

int ScaleRun(int levels, shellsmooth::SmoothStage stage, const std::filesystem::path& dir,
             const std::filesystem::path& write_input) {
  namespace testing = shellsmooth::testing;
  using shellsmooth::quality::Metric;
  const std::string name = dir.filename().string();
  auto fail = [&](const absl::Status& status) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), std::string(status.message()).c_str());
    return 1;
  };
  const Clock::time_point t0 = Clock::now();
  auto brep = shellsmooth::ReadGeometryFile(testing::CaseGeometry(dir));
  if (!brep.ok()) return fail(brep.status());
  auto mesh = shellsmooth::ReadMeshFile(testing::CaseMesh(dir));
  if (!mesh.ok()) return fail(mesh.status());
  auto geometry = shellsmooth::PrepareGeometry(std::move(*brep));
  if (!geometry.ok()) return fail(geometry.status());
  const double t_init = Since(t0);
  const Clock::time_point t1 = Clock::now();
  int64_t displaced = 0;
  if (levels > 0) {
    for (int k = 0; k < levels; ++k) {
      auto finer = shellsmooth::bench::SubdivideMesh(*mesh, **geometry);
      if (!finer.ok()) return fail(finer.status());
      *mesh = *std::move(finer);
    }
    auto moved = shellsmooth::bench::DisplaceMesh(*mesh, **geometry, 0.3, 0x5eed);
    if (!moved.ok()) return fail(moved.status());
    displaced = *moved;
  }
  const double t_subdivide = Since(t1);
  if (!write_input.empty()) {
    if (absl::Status s = shellsmooth::WriteMeshFile(*mesh, write_input); !s.ok()) return fail(s);
  }
  shellsmooth::SmoothOptions options;
  options.stage = stage;
  const Clock::time_point t2 = Clock::now();
  auto result = shellsmooth::SmoothMesh(*mesh, *geometry, options, {}, nullptr, t_init);
  if (!result.ok()) return fail(result.status());
  const double t_smooth = Since(t2);
  const auto& t = result->timings;
  const int elements = mesh->NumElements();
  const double rss = PeakRssMiB();
  std::printf(
      "%-20s K=%d x%-3d %9d elements %9d nodes (%lld displaced) | t_init %.3f t_subdivide %.3f "
      "t_global %.3f (edge %.3f face %.3f proj %.3f, %zu it) t_local %.3f smooth %.3f s | %.3f "
      "us/element | distortion %d -> %d, taper %d -> %d, inverted %d -> %d | peak RSS %.0f MiB, "
      "%.0f "
      "B/element\n",
      name.c_str(), levels, 1 << (2 * levels), elements, mesh->NumNodes(),
      static_cast<long long>(displaced), t_init, t_subdivide, t.t_edge + t.t_face + t.t_proj,
      t.t_edge, t.t_face, t.t_proj, result->iterations.size(), t.t_local, t_smooth,
      1e6 * t_smooth / std::max(1, elements), Summary(result->before, Metric::kDistortion).failing,
      Summary(result->after, Metric::kDistortion).failing,
      Summary(result->before, Metric::kTaper).failing,
      Summary(result->after, Metric::kTaper).failing, result->before.inverted.value_or(-1),
      result->after.inverted.value_or(-1), rss, rss * 1048576.0 / std::max(1, elements));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  namespace testing = shellsmooth::testing;
  if (argc > 1 && std::string(argv[1]) == "--subdivide") {
    int levels = -1;
    shellsmooth::SmoothStage stage = shellsmooth::SmoothStage::kBoth;
    fs::path dir, write_input;
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      if (levels < 0 && i == 2) {
        levels = std::atoi(argv[i]);
      } else if (arg == "--write-input" && i + 1 < argc) {
        write_input = argv[++i];
      } else if (arg == "--stage" && i + 1 < argc) {
        const std::string value = argv[++i];
        stage =
            value == "global" ? shellsmooth::SmoothStage::kGlobal : shellsmooth::SmoothStage::kBoth;
      } else {
        dir = arg;
      }
    }
    if (levels < 0 || levels > 4 || dir.empty() || !testing::IsCaseDir(dir)) {
      std::fprintf(stderr,
                   "usage: shellsmooth-bench --subdivide K [--stage global|both] "
                   "[--write-input MESH.msh] CASE_DIR   (0 <= K <= 4; CASE_DIR holds "
                   "geometry.msh and mesh.msh)\n");
      return 2;
    }
    return ScaleRun(levels, stage, dir, write_input);
  }
  const fs::path data = argc > 1 ? fs::path(argv[1]) : testing::BundledDataDir();
  std::vector<fs::path> cases;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(data, ec)) {
    if (testing::IsCaseDir(entry.path())) {
      cases.push_back(entry.path());
    }
  }
  if (cases.empty()) {
    std::fprintf(stderr,
                 "shellsmooth-bench: no case (geometry.msh[.gz] + mesh.msh[.gz]) under %s\n",
                 data.string().c_str());
    return 1;
  }
  std::sort(cases.begin(), cases.end());
  std::printf(
      "%-20s %-6s %7s %7s %7s %7s %7s %7s %7s %3s %-14s | %7s %7s %5s -> %7s %7s %5s | %9s %6s\n",
      "case", "scheme", "n_edge", "n_face", "t_init", "t_edge", "t_face", "t_proj", "t_total", "it",
      "stop", "min_d", "mean_d", "<0.3", "min_d", "mean_d", "<0.3", "us/node", "x_paper");
  int failures = 0;
  for (const fs::path& dir : cases) {
    const std::string name = dir.filename().string();
    for (shellsmooth::SmoothScheme scheme :
         {shellsmooth::SmoothScheme::kLocal, shellsmooth::SmoothScheme::kGlobal}) {
      const Clock::time_point t0 = Clock::now();
      auto brep = shellsmooth::ReadGeometryFile(testing::CaseGeometry(dir));
      auto mesh = shellsmooth::ReadMeshFile(testing::CaseMesh(dir));
      if (!brep.ok() || !mesh.ok()) {
        std::fprintf(
            stderr, "%s: %s\n", name.c_str(),
            std::string(!brep.ok() ? brep.status().message() : mesh.status().message()).c_str());
        ++failures;
        break;
      }
      auto geometry = shellsmooth::PrepareGeometry(std::move(*brep));
      if (!geometry.ok()) {
        std::fprintf(stderr, "%s: %s\n", name.c_str(),
                     std::string(geometry.status().message()).c_str());
        ++failures;
        break;
      }
      shellsmooth::SmoothOptions options;
      options.global.scheme = scheme;
      // SHELLSMOOTH_BENCH_EDGE_WEIGHTS=uniform | inverse_square: α = 1 or the paper's 1/ℓ0²
      // instead of the default capped weights.
      if (const char* w = std::getenv("SHELLSMOOTH_BENCH_EDGE_WEIGHTS"); w != nullptr) {
        if (std::string(w) == "uniform") {
          options.global.edge_weights = shellsmooth::EdgeWeights::kUniform;
        } else if (std::string(w) == "inverse_square") {
          options.global.edge_weights = shellsmooth::EdgeWeights::kInverseInitialLengthSquared;
        }
      }
      const bool verbose = std::getenv("SHELLSMOOTH_BENCH_VERBOSE") != nullptr;
      auto sink = [&](const shellsmooth::ProgressEvent& ev) {
        if (!verbose) return;
        std::printf(
            "  %-6s it %2d curves %4d faces %4d failing %5d max_move_rel %.4f min_d %.4f "
            "mean_d %.4f t %.2f\n",
            ev.stage.c_str(), ev.iteration, ev.active_curves, ev.active_faces, ev.failing,
            ev.max_move_rel, ev.min_distortion, ev.mean_distortion, ev.elapsed_s);
      };
      auto result = shellsmooth::SmoothMesh(*mesh, *geometry, options, sink, nullptr, Since(t0));
      if (!result.ok()) {
        std::fprintf(stderr, "%s: %s\n", name.c_str(),
                     std::string(result.status().message()).c_str());
        ++failures;
        continue;
      }
      const auto& t = result->timings;
      const auto& b = Distortion(result->before);
      const auto& a = Distortion(result->after);
      const double nodes = std::max(1, t.n_edge + t.n_face);
      const double us_per_node = 1e6 * t.t_total / nodes;
      const double paper_us = 1e6 * kPaperSeconds / kPaperNodes;
      std::printf(
          "%-20s %-6s %7d %7d %7.3f %7.3f %7.3f %7.3f %7.3f %3zu %-14s | %7.4f %7.4f %5d -> "
          "%7.4f %7.4f %5d | %9.2f %6.1f\n",
          name.c_str(), scheme == shellsmooth::SmoothScheme::kLocal ? "local" : "global", t.n_edge,
          t.n_face, t.t_init, t.t_edge, t.t_face, t.t_proj, t.t_total, result->iterations.size(),
          result->stop_reason.c_str(), b.min, b.mean, b.failing, a.min, a.mean, a.failing,
          us_per_node, paper_us / us_per_node);
      std::fflush(stdout);
    }
  }
  std::printf("paper body panel 1: %.2f us/node (22.65 s / 61,592 nodes); x_paper = speed-up\n",
              1e6 * kPaperSeconds / kPaperNodes);
  return failures == 0 ? 0 : 1;
}
