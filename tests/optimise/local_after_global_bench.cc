// Benchmark (not a ctest): global smoothing (SmoothMesh, stage global, default options) then
// RunLocalSmoothing with each optimiser, on every bundled case: failures before/after,
// optimisations, thread CPU time per optimisation, and the invariants (inverted, off-geometry).
// Usage: [LOCAL_BENCH_METHOD=powell_brent|bobyqa|cobyla|praxis] [LOCAL_BENCH_JOINT=off|praxis|
// bobyqa|cobyla] [LOCAL_BENCH_NO_COUNT=1] [LOCAL_BENCH_ITERATIONS=n] [LOCAL_BENCH_NO_REPAIR=1]
// [LOCAL_BENCH_NO_CHAIN=1] [LOCAL_BENCH_NO_CHAIN_INTERVALS=1] [LOCAL_BENCH_NO_SKIP=1]
// [LOCAL_BENCH_REPAIR_NODES|_SAMPLES|_PER_AXIS|_REACH|_SWEEPS|_LEVELS|_CANDIDATES|_OWN_EVALS|_BLOCK_EVALS|
// _POLISH_EVALS=n] (the repair-move settings of LocalOptimiserSettings)
// [LOCAL_BENCH_RESTARTS=n] [LOCAL_BENCH_RESTART_SAMPLES=n] [LOCAL_BENCH_RESTART_REACH=x]
// [LOCAL_BENCH_NEVER_WORSE=1 (LocalSmoothOptions::constraints_never_worse)]
// [LOCAL_BENCH_GLOBAL_SCHEME=local] [LOCAL_BENCH_GLOBAL_ITERATIONS=n] (the global smoothing that
// makes the start: other starts for checking that a setting's gain is not one start's luck)
// local_after_global_bench [case ...]
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/optimise/local_smoother.h"
#include "core/quality/reference_normals.h"
#include "core/pipeline/smooth_mesh.h"
#include "tests/common/test_data.h"
#include "tests/optimise/case_check.h"

int main(int argc, char** argv) {
  using namespace shellsmooth;
  std::vector<std::string> cases;
  for (int i = 1; i < argc; ++i) cases.push_back(argv[i]);
  if (cases.empty()) cases = shellsmooth::testing::AllCases();
  const char* only = std::getenv("LOCAL_BENCH_METHOD");
  const std::pair<LocalOptimiser, const char*> methods[] = {
      {LocalOptimiser::kPowellBrent, "powell_brent"},
      {LocalOptimiser::kNloptBobyqa, "bobyqa"},
      {LocalOptimiser::kNloptCobyla, "cobyla"},
      {LocalOptimiser::kNloptPraxis, "praxis"}};
  for (const std::string& name : cases) {
    auto loaded = shellsmooth::testing::LoadCase(shellsmooth::testing::CaseDir(name));
    if (!loaded.ok()) {
      std::printf("%s: %s\n", name.c_str(), std::string(loaded.status().message()).c_str());
      continue;
    }
    SmoothOptions so;
    so.stage = SmoothStage::kGlobal;
    if (const char* v = std::getenv("LOCAL_BENCH_GLOBAL_SCHEME"); v && std::string(v) == "local") {
      so.global.scheme = SmoothScheme::kLocal;
    }
    if (const char* v = std::getenv("LOCAL_BENCH_GLOBAL_ITERATIONS")) {
      so.global.iterations = std::atoi(v);
    }
    auto global = SmoothMesh(loaded->mesh, loaded->geometry, so);
    if (!global.ok()) {
      std::printf("%s: global: %s\n", name.c_str(),
                  std::string(global.status().message()).c_str());
      continue;
    }
    for (const auto& [method, label] : methods) {
      if (only != nullptr && std::string(only) != label) continue;
      ShellMesh mesh = global->mesh;
      auto binding = MeshBinding::Bind(mesh, loaded->geometry);
      if (!binding.ok()) {
        std::printf("%s: bind: %s\n", name.c_str(),
                    std::string(binding.status().message()).c_str());
        break;
      }
      LocalOptimiserSettings settings;
      settings.optimiser = method;
      if (const char* j = std::getenv("LOCAL_BENCH_JOINT")) {
        const std::string js(j);
        if (js == "off") settings.joint_moves = false;
        if (js == "praxis") settings.joint_method = optimise::NloptMethod::kPraxis;
        if (js == "bobyqa") settings.joint_method = optimise::NloptMethod::kBobyqa;
        if (js == "cobyla") settings.joint_method = optimise::NloptMethod::kCobyla;
      }
      if (std::getenv("LOCAL_BENCH_NO_COUNT") != nullptr) settings.count_objective = false;
      if (std::getenv("LOCAL_BENCH_NO_REPAIR") != nullptr) settings.repair_moves = false;
      if (std::getenv("LOCAL_BENCH_NO_CHAIN") != nullptr) settings.repair_chain = false;
      if (std::getenv("LOCAL_BENCH_NO_SKIP") != nullptr) settings.skip_unchanged = false;
      if (std::getenv("LOCAL_BENCH_NO_CHAIN_INTERVALS") != nullptr) {
        settings.joint_chain_intervals = false;
      }
      auto env_int = [](const char* key, int& value) {
        if (const char* v = std::getenv(key)) value = std::atoi(v);
      };
      env_int("LOCAL_BENCH_REPAIR_NODES", settings.repair_max_nodes);
      env_int("LOCAL_BENCH_REPAIR_SAMPLES", settings.repair_samples);
      env_int("LOCAL_BENCH_REPAIR_PER_AXIS", settings.repair_samples_per_axis);
      env_int("LOCAL_BENCH_REPAIR_SWEEPS", settings.repair_sweeps);
      env_int("LOCAL_BENCH_REPAIR_LEVELS", settings.repair_levels);
      env_int("LOCAL_BENCH_REPAIR_CANDIDATES", settings.repair_candidates);
      env_int("LOCAL_BENCH_REPAIR_OWN_EVALS", settings.repair_own_evaluations);
      env_int("LOCAL_BENCH_REPAIR_BLOCK_EVALS", settings.repair_block_evaluations);
      env_int("LOCAL_BENCH_REPAIR_POLISH_EVALS", settings.repair_polish_evaluations);
      env_int("LOCAL_BENCH_RESTARTS", settings.restarts);
      env_int("LOCAL_BENCH_RESTART_SAMPLES", settings.restart_repair_samples);
      if (const char* v = std::getenv("LOCAL_BENCH_RESTART_REACH"))
        settings.restart_repair_reach = std::atof(v);
      if (const char* v = std::getenv("LOCAL_BENCH_REPAIR_REACH"))
        settings.repair_reach = std::atof(v);
      LocalSmoothOptions options;
      if (const char* n = std::getenv("LOCAL_BENCH_ITERATIONS")) options.iterations = std::atoi(n);
      if (std::getenv("LOCAL_BENCH_NEVER_WORSE") != nullptr) options.constraints_never_worse = true;
      auto normals = quality::ComputeReferenceNormals(mesh, loaded->geometry->brep);
      if (!normals.ok()) {
        std::printf("%s: normals: %s\n", name.c_str(),
                    std::string(normals.status().message()).c_str());
        break;
      }
      const double worst_before = WorstTargetValue(mesh, options.target, *normals);
      timespec c0{}, c1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      auto stats = RunLocalSmoothing(mesh, *binding, options, quality::Thresholds{}, {}, nullptr,
                                     settings);
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      if (!stats.ok()) {
        std::printf("%s: %s\n", name.c_str(), std::string(stats.status().message()).c_str());
        continue;
      }
      const double cpu = (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
      const int ops = stats->face_optimisations + stats->edge_optimisations +
                      stats->joint_optimisations;
      std::string per_iteration;
      for (const ProgressEvent& ev : stats->iterations) {
        per_iteration += std::to_string(ev.failing) + " ";
      }
      std::printf(
          "%-20s %-13s taper failing (after global) %5d -> %5d  %5d face + %5d edge "
          "optimisations  wall %.3f s  cpu %.4f ms/opt  %.1f evals/opt  %s\n"
          "    joint optimisations %d (%d accepted) %.3f s, of which repair %d (%d) %.3f s\n"
          "    worst taper %.4f -> %.4f; per iteration: %s\n",
          name.c_str(), label, stats->failing_before, stats->failing_after,
          stats->face_optimisations, stats->edge_optimisations,
          stats->t_edge_optimisation + stats->t_face_optimisation + stats->t_joint_optimisation,
          ops > 0 ? 1e3 * cpu / ops : 0.0,
          ops > 0 ? static_cast<double>(stats->evaluations) / ops : 0.0, stats->stop_reason.c_str(),
          stats->joint_optimisations, stats->joint_moves, stats->t_joint_optimisation,
          stats->repair_optimisations, stats->repair_moves, stats->t_repair, worst_before,
          WorstTargetValue(mesh, options.target, *normals), per_iteration.c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}
