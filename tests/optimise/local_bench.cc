// Benchmark (not a ctest): RunLocalSmoothing on every bundled case with each optimiser
// (Powell/Brent, NLopt BOBYQA, COBYLA, PRAXIS): failures before/after, optimisations, time.
// Usage: [LOCAL_BENCH_METHOD=powell_brent|bobyqa|cobyla|praxis] [LOCAL_BENCH_NO_REPAIR=1]
// [LOCAL_BENCH_ALLOW_NEW_FAILURES=1] [LOCAL_BENCH_XTOL=x] [LOCAL_BENCH_POWELL_ITERATIONS=n]
// [LOCAL_BENCH_REPAIR_CANDIDATES=n] [LOCAL_BENCH_DIAGNOSE=1] local_bench [case ...]
#include <chrono>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/optimise/local_smoother.h"
#include "tests/common/test_data.h"
#include "tests/optimise/case_check.h"

int main(int argc, char** argv) {
  using namespace shellsmooth;
  std::vector<std::string> cases;
  for (int i = 1; i < argc; ++i) cases.push_back(argv[i]);
  if (cases.empty()) cases = shellsmooth::testing::AllCases();
  const char* only = std::getenv("LOCAL_BENCH_METHOD");  // e.g. "powell_brent"
  const std::pair<LocalOptimiser, const char*> methods[] = {
      {LocalOptimiser::kPowellBrent, "powell_brent"},
      {LocalOptimiser::kNloptBobyqa, "bobyqa"},
      {LocalOptimiser::kNloptCobyla, "cobyla"},
      {LocalOptimiser::kNloptPraxis, "praxis"}};
  std::printf("%-20s %-13s %7s %7s %6s %6s %6s %6s %9s %9s %8s %9s %s\n", "case", "method",
              "before", "after", "faceop", "edgeop", "fmove", "emove", "t_face", "t_edge",
              "ms/opt", "evals/opt", "stop");
  for (const std::string& name : cases) {
    auto loaded = shellsmooth::testing::LoadCase(shellsmooth::testing::CaseDir(name));
    if (!loaded.ok()) {
      std::printf("%s: %s\n", name.c_str(), std::string(loaded.status().message()).c_str());
      continue;
    }
    for (const auto& [method, label] : methods) {
      if (only != nullptr && std::string(only) != label) continue;
      ShellMesh mesh = loaded->mesh;
      auto binding = MeshBinding::Bind(mesh, loaded->geometry);
      if (!binding.ok()) {
        std::printf("%s: bind: %s\n", name.c_str(), std::string(binding.status().message()).c_str());
        break;
      }
      LocalOptimiserSettings settings;
      settings.optimiser = method;
      if (std::getenv("LOCAL_BENCH_ALLOW_NEW_FAILURES") != nullptr) settings.keep_passing = false;
      if (std::getenv("LOCAL_BENCH_NO_REPAIR") != nullptr) settings.repair_moves = false;
      if (const char* tol = std::getenv("LOCAL_BENCH_XTOL")) {
        settings.powell.line.xtol_abs = settings.brent.xtol_abs = std::atof(tol);
      }
      if (const char* it = std::getenv("LOCAL_BENCH_POWELL_ITERATIONS")) {
        settings.powell.max_iterations = std::atoi(it);
      }
      if (const char* v = std::getenv("LOCAL_BENCH_REPAIR_CANDIDATES")) {
        settings.repair_candidates = std::atoi(v);
      }
      timespec c0{}, c1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      auto stats = RunLocalSmoothing(mesh, *binding, LocalSmoothOptions{}, quality::Thresholds{},
                                     {}, nullptr, settings);
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      const double cpu = (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
      if (!stats.ok()) {
        std::printf("%s: %s\n", name.c_str(), std::string(stats.status().message()).c_str());
        continue;
      }
      const int ops = stats->face_optimisations + stats->edge_optimisations +
                      stats->joint_optimisations;
      std::printf("%-20s %-13s %7d %7d %6d %6d %6d %6d %9.4f %9.4f %8.4f %9.1f %s\n"
                  "    joint optimisations %d (%d accepted) %.4f s\n",
                  name.c_str(), label, stats->failing_before, stats->failing_after,
                  stats->face_optimisations, stats->edge_optimisations, stats->face_moves,
                  stats->edge_moves, stats->t_face_optimisation, stats->t_edge_optimisation,
                  ops > 0 ? 1e3 *
                                (stats->t_face_optimisation + stats->t_edge_optimisation +
                                 stats->t_joint_optimisation) /
                                ops
                          : 0.0,
                  ops > 0 ? static_cast<double>(stats->evaluations) / ops : 0.0,
                  stats->stop_reason.c_str(), stats->joint_optimisations, stats->joint_moves,
                  stats->t_joint_optimisation);
      std::string per_iteration;
      for (const ProgressEvent& ev : stats->iterations) {
        per_iteration += std::to_string(ev.failing) + " ";
      }
      std::printf("    failing per iteration: %s\n", per_iteration.c_str());
      std::printf("    thread CPU time of the whole run %.4f s = %.4f ms per optimisation "
                  "(wall t_total %.4f s)\n",
                  cpu, ops > 0 ? 1e3 * cpu / ops : 0.0, stats->t_total);
      if (std::getenv("LOCAL_BENCH_DIAGNOSE") != nullptr) {
        auto normals = quality::ComputeReferenceNormals(mesh, loaded->geometry->brep);
        int hist[5][5] = {};  // [face nodes][curve nodes]
        for (int32_t e = 0; e < mesh.NumElements(); ++e) {
          if (!mesh.IsQuad(e)) continue;
          std::array<Vec3, 4> c;
          for (int k = 0; k < 4; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
          if (quality::Taper(quality::Corners(c.data(), 4)) < 0.5) continue;
          int nf = 0, nc = 0;
          for (int k = 0; k < 4; ++k) {
            const EntityDim d = binding->locations()[mesh.element_nodes[e][k]].dim;
            nf += d == EntityDim::kFace;
            nc += d == EntityDim::kCurve;
          }
          ++hist[nf][nc];
        }
        for (int f = 0; f < 5; ++f)
          for (int c = 0; c < 5; ++c)
            if (hist[f][c]) std::printf("    failing quads with %d face, %d curve nodes: %d\n", f, c, hist[f][c]);
        (void)normals;
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
