// shellsmooth-bench [DATA_DIR]: global smoothing of every case (folders with geometry.msh[.gz]
// and mesh.msh[.gz]; default: the bundled tests/data) in both schemes, printing the paper's Table 2 columns (n_edge, n_face, t_init incl.
// parse, t_edge, t_face, t_proj, t_total, seconds), distortion before / after (min, mean, count
// below the 0.3 threshold) and the per-node rate against the paper's body panel 1 (22.65 s for
// 61,592 smoothed nodes).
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
#include "tests/common/test_data.h"

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr double kPaperSeconds = 22.65;
constexpr double kPaperNodes = 61592.0;

const shellsmooth::quality::MetricSummary& Distortion(const shellsmooth::quality::QualityReport& r) {
  return r.metrics[static_cast<size_t>(shellsmooth::quality::Metric::kDistortion)];
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  namespace testing = shellsmooth::testing;
  const fs::path data = argc > 1 ? fs::path(argv[1]) : testing::BundledDataDir();
  std::vector<fs::path> cases;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(data, ec)) {
    if (testing::IsCaseDir(entry.path())) {
      cases.push_back(entry.path());
    }
  }
  if (cases.empty()) {
    std::fprintf(stderr, "shellsmooth-bench: no case (geometry.msh[.gz] + mesh.msh[.gz]) under %s\n",
                 data.string().c_str());
    return 1;
  }
  std::sort(cases.begin(), cases.end());
  std::printf("%-20s %-6s %7s %7s %7s %7s %7s %7s %7s %3s %-14s | %7s %7s %5s -> %7s %7s %5s | %9s %6s\n",
              "case", "scheme", "n_edge", "n_face", "t_init", "t_edge", "t_face", "t_proj",
              "t_total", "it", "stop", "min_d", "mean_d", "<0.3", "min_d", "mean_d", "<0.3",
              "us/node", "x_paper");
  int failures = 0;
  for (const fs::path& dir : cases) {
    const std::string name = dir.filename().string();
    for (shellsmooth::SmoothScheme scheme :
         {shellsmooth::SmoothScheme::kLocal, shellsmooth::SmoothScheme::kGlobal}) {
      const Clock::time_point t0 = Clock::now();
      auto brep = shellsmooth::ReadGeometryFile(testing::CaseGeometry(dir));
      auto mesh = shellsmooth::ReadMeshFile(testing::CaseMesh(dir));
      if (!brep.ok() || !mesh.ok()) {
        std::fprintf(stderr, "%s: %s\n", name.c_str(),
                     std::string(!brep.ok() ? brep.status().message() : mesh.status().message())
                         .c_str());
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
        std::printf("  %-6s it %2d curves %4d faces %4d failing %5d max_move_rel %.4f min_d %.4f "
                    "mean_d %.4f t %.2f\n",
                    ev.stage.c_str(), ev.iteration, ev.active_curves, ev.active_faces,
                    ev.failing, ev.max_move_rel, ev.min_distortion, ev.mean_distortion,
                    ev.elapsed_s);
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
          name.c_str(), scheme == shellsmooth::SmoothScheme::kLocal ? "local" : "global",
          t.n_edge, t.n_face, t.t_init, t.t_edge, t.t_face, t.t_proj, t.t_total,
          result->iterations.size(), result->stop_reason.c_str(), b.min, b.mean, b.failing,
          a.min, a.mean, a.failing, us_per_node, paper_us / us_per_node);
      std::fflush(stdout);
    }
  }
  std::printf("paper body panel 1: %.2f us/node (22.65 s / 61,592 nodes); x_paper = speed-up\n",
              1e6 * kPaperSeconds / kPaperNodes);
  return failures == 0 ? 0 : 1;
}
