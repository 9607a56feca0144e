// NLopt's derivative-free local methods behind one call (docs/algorithms.md §4.4), for comparison
// with Powell/Brent: BOBYQA (bounds), COBYLA (bounds), PRAXIS (bounds enforced by the objective's
// barrier, as NLopt documents). Constraints beyond the box are the caller's extreme barrier
// (objective ≥ 1e30 outside).
#pragma once

#include <span>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"

namespace shellsmooth::optimise {

enum class NloptMethod { kBobyqa, kCobyla, kPraxis };

struct NloptOptions {
  double xtol_abs = 1e-6;  // per coordinate
  double ftol_rel = 1e-6;
  int max_evaluations = 200;
  double initial_step = 0.0;  // per coordinate, 0: NLopt's default from the bounds
  // PRAXIS draws random numbers from NLopt's generator (thread-local in NLopt's build); it is
  // re-seeded with `seed` (nlopt_srand) before every run, so a run is reproducible.
  unsigned long seed = 1;
};

struct NloptResult {
  std::vector<double> x;
  double fx = 0.0;
  int evaluations = 0;
  int nlopt_code = 0;  // nlopt_result
};

// Minimises f over lower ≤ x ≤ upper from x0 (inside the box; 1 ≤ n ≤ 2 typical, any n
// accepted). The result is the best point evaluated, never worse than x0.
// Errors: InvalidArgument for mismatched sizes, x0 outside the box or NLopt refusing the
// problem (e.g. BOBYQA with n = 1), naming the method and NLopt's code.
absl::StatusOr<NloptResult> MinimiseNlopt(NloptMethod method,
                                          absl::FunctionRef<double(std::span<const double>)> f,
                                          std::span<const double> x0,
                                          std::span<const double> lower,
                                          std::span<const double> upper,
                                          const NloptOptions& options = {});

const char* NloptMethodName(NloptMethod method);

}  // namespace shellsmooth::optimise
