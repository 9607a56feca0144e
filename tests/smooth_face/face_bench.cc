// Timing of SmoothFace per node per Picard iteration on a ~40k-node mixed quad/triangle patch
// (200×200 grid, every fifth quad split, interior perturbed by 25 % of the spacing).
// Not a ctest: run `face_bench [grid_size [label_substring]]` by hand.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <string>

#include "core/smooth/face_smoother.h"
#include "tests/smooth_face/face_patches.h"

namespace {

using shellsmooth::FacePatch;
using shellsmooth::FaceSmoothOptions;
using shellsmooth::FaceSmoothScheme;

const char* g_filter = nullptr;  // optional substring of the labels to run

void Run(const char* label, const FacePatch& input, FaceSmoothOptions o) {
  if (g_filter != nullptr && std::string(label).find(g_filter) == std::string::npos) return;
  FacePatch p = input;
  o.tolerance = 0.0;  // run every iteration
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<shellsmooth::FaceSmoothResult> r = shellsmooth::SmoothFace(p, o);
  const auto t1 = std::chrono::steady_clock::now();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!r.ok()) {
    std::printf("%-34s error: %s\n", label, std::string(r.status().message()).c_str());
    return;
  }
  const double sec = std::chrono::duration<double>(t1 - t0).count();
  const double node_iters = static_cast<double>(r->free_nodes) * std::max(1, r->iterations);
  std::printf(
      "%-34s free=%d it=%d wall=%.2f s cpu=%.2f s  %.2f us(wall) %.2f us(cpu) per node per "
      "iteration  max_move_rel=%.2e rejected=%d shortened=%d valid=%s stop=%s\n",
      label, r->free_nodes, r->iterations, sec, cpu, sec / node_iters * 1e6,
      cpu / node_iters * 1e6, r->max_move_rel, r->rejected_moves,
      r->shortened_moves, shellsmooth::testing::AllValid(p) ? "yes" : "NO",
      std::string(shellsmooth::FaceSmoothStopName(r->stop)).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  if (argc > 2) g_filter = argv[2];
  FacePatch p = shellsmooth::testing::MakeGrid(shellsmooth::testing::Uniform(n, 1.0),
                                               shellsmooth::testing::Uniform(n, 1.0),
                                               [](int i, int j) { return (i + 3 * j) % 5 == 0; });
  shellsmooth::testing::Perturb(p, 0.25);
  std::printf("patch: %zu nodes, %zu elements\n", p.uv.size(), p.elements.size());

  FaceSmoothOptions o;
  o.picard_iterations = 5;
  o.scheme = FaceSmoothScheme::kLocalGaussSeidel;
  Run("local, default weights", p, o);
  o.weights = {1.0, 0.0, 0.0, 0.0, 0.0};
  Run("local, length only", p, o);
  o.weights = {};
  o.scheme = FaceSmoothScheme::kGlobalSystem;
  Run("global, default (auto solver)", p, o);
  o.direct_solver_max_nonzeros = int64_t{1} << 40;
  Run("global, default, SparseLU forced", p, o);
  o.direct_solver_max_nonzeros = 0;
  o.multigrid_min_unknowns = -1;
  Run("global, default, BiCGSTAB+Jacobi forced", p, o);
  o.multigrid_min_unknowns = 0;
  Run("global, default, BiCGSTAB+AMG forced", p, o);
  o.multigrid_min_unknowns = FaceSmoothOptions{}.multigrid_min_unknowns;
  o.direct_solver_max_nonzeros = 1'000'000;
  o.weights = {1.0, 0.0, 0.0, 0.0, 0.0};
  Run("global, length only (n x n)", p, o);
  o.weights = {0.0, 0.0, 0.0, 1.0, 0.0};
  Run("global, winslow (n x n)", p, o);
  return 0;
}
