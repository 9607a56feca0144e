// Diagnostic tool (not a ctest): global smoothing then RunLocalSmoothing (default settings) on
// the bundled cases, then the classification of tools/failure_classes/failure_classes.h of every
// element still failing. Usage: [CLASSIFY_VERBOSE=1] [CLASSIFY_CLUSTER_SAMPLING=x (× the cluster
// search's samples per node)] [CLASSIFY_FACE_NODE_CLUSTERS=1 (clusters with face nodes too)]
// [CLASSIFY_CLUSTER_ONLY=i,j,... (cluster claims for these element indices only)]
// [CLASSIFY_WHOLE_FACE_SAMPLES=n (face nodes' depth-first samples cover the whole face too)]
// [CLASSIFY_STRONG_REPAIR=1 (then StrongRepair on the output: are its failures local optima?)
//  [CLASSIFY_STRONG_REPAIR_NEIGHBOUR=1 (with one neighbour node added to the element's)]]
// local_failure_classify [case ...]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/optimise/local_smoother.h"
#include "core/quality/reference_normals.h"
#include "core/pipeline/smooth_mesh.h"
#include "tests/common/test_data.h"
#include "tests/optimise/case_check.h"
#include "tools/failure_classes/failure_classes.h"

int main(int argc, char** argv) {
  using namespace shellsmooth;
  std::vector<std::string> cases;
  for (int i = 1; i < argc; ++i) cases.push_back(argv[i]);
  if (cases.empty()) cases = shellsmooth::testing::AllCases();
  for (const std::string& name : cases) {
    auto loaded = shellsmooth::testing::LoadCase(shellsmooth::testing::CaseDir(name));
    if (!loaded.ok()) continue;
    SmoothOptions so;
    so.stage = SmoothStage::kGlobal;
    auto global = SmoothMesh(loaded->mesh, loaded->geometry, so);
    if (!global.ok()) continue;
    ShellMesh mesh = global->mesh;
    auto binding = MeshBinding::Bind(mesh, loaded->geometry);
    if (!binding.ok()) continue;
    auto normals = quality::ComputeReferenceNormals(mesh, loaded->geometry->brep);
    if (!normals.ok()) continue;
    shellsmooth::diagnostics::ClassifyOptions co;
    co.verbose = std::getenv("CLASSIFY_VERBOSE") != nullptr;
    if (const char* v = std::getenv("CLASSIFY_CLUSTER_SAMPLING"))
      co.cluster_sampling = std::atof(v);
    co.face_node_clusters = std::getenv("CLASSIFY_FACE_NODE_CLUSTERS") != nullptr;
    if (const char* v = std::getenv("CLASSIFY_WHOLE_FACE_SAMPLES"))
      co.whole_face_samples = std::atoi(v);
    if (const char* v = std::getenv("CLASSIFY_CLUSTER_ONLY")) {  // element indices, comma-separated
      for (const char* p = v; *p != '\0';) {
        co.cluster_only.push_back(static_cast<int32_t>(std::strtol(p, const_cast<char**>(&p), 10)));
        if (*p == ',') ++p;
      }
    }
    const std::vector<uint32_t> held_at_start = shellsmooth::diagnostics::HeldConstraints(
        mesh, LocalSmoothOptions{}, quality::Thresholds{}, *normals);
    auto stats =
        RunLocalSmoothing(mesh, *binding, LocalSmoothOptions{}, quality::Thresholds{}, {}, nullptr);
    if (!stats.ok()) continue;
    std::printf("%s: %d -> %d\n", name.c_str(), stats->failing_before, stats->failing_after);
    const shellsmooth::diagnostics::FailureClasses fc =
        shellsmooth::diagnostics::ClassifyFailures(mesh, *binding, *normals, held_at_start, co);
    std::printf("%s classes:", name.c_str());
    for (const auto& [k, v] : fc.classes) std::printf(" %s=%d", k.c_str(), v);
    std::printf("\n  node dims:");
    for (const auto& [k, v] : fc.dims) std::printf(" %s=%d", k.c_str(), v);
    std::printf("\n  out of reach %d; fixed %d of the %d reachable (%.1f %%)\n", fc.out_of_reach,
                stats->failing_before - stats->failing_after,
                stats->failing_before - fc.out_of_reach,
                100.0 * (stats->failing_before - stats->failing_after) /
                    std::max(1, stats->failing_before - fc.out_of_reach));
    if (std::getenv("CLASSIFY_STRONG_REPAIR") != nullptr) {
      const bool neighbour = std::getenv("CLASSIFY_STRONG_REPAIR_NEIGHBOUR") != nullptr;
      auto fixed =
          shellsmooth::diagnostics::StrongRepair(mesh, loaded->geometry, *normals, co, neighbour);
      if (!fixed.ok()) {
        std::printf("%s strong repair: %s\n", name.c_str(),
                    std::string(fixed.status().message()).c_str());
        continue;
      }
      std::printf("%s strong repair%s, fixed per pass:", name.c_str(),
                  neighbour ? " (+ a neighbour node)" : "");
      for (int f : *fixed) std::printf(" %d", f);
      const std::vector<uint32_t> held_after = shellsmooth::diagnostics::HeldConstraints(
          mesh, LocalSmoothOptions{}, quality::Thresholds{}, *normals);
      int regressed = 0;
      for (size_t e = 0; e < held_after.size(); ++e)
        regressed += (held_at_start[e] & ~held_after[e]) != 0;
      std::printf("; %d -> %d failing; constraints regressed against the stage input: %d\n",
                  stats->failing_after, CountFailing(mesh, LocalSmoothOptions{}.target, *normals),
                  regressed);
    }
  }
  return 0;
}
