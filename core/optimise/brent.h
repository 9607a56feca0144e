// Bounded Brent minimisation in one dimension (docs/algorithms.md §4.2; Numerical Recipes 3rd ed.
// §10.3, Forsythe–Malcolm–Moler `fmin`): golden-section search safeguarded with inverse
// parabolic steps, on a known feasible interval [a, b] (no bracketing step).
//
// Extreme barrier: f may return a huge value (e.g. 1e30, or +inf) where the point is not
// feasible; Brent only compares values, so such points are simply never accepted as the best.
// Every evaluation lies inside [a, b], and the result is never worse than the start point x0
// when one is given.
#pragma once

#include <optional>

#include "absl/functional/function_ref.h"

namespace shellsmooth::optimise {

struct BrentOptions {
  double xtol_abs = 1e-8;  // absolute tolerance on x (units of x)
  double xtol_rel = 1e-6;  // relative tolerance on x: tol1 = xtol_rel·|x| + xtol_abs
  int max_evaluations = 100;
};

struct BrentResult {
  double x = 0.0;   // best point found, in [a, b]
  double fx = 0.0;  // f(x)
  int evaluations = 0;  // calls of f made (f0, when given, is not counted)
  bool converged = false;  // the interval shrank below the tolerance
};

// Minimises f on [a, b] (a < b; a ≥ b returns x = a, 0 evaluations, f(a) evaluated once).
// `x0`/`f0`: an optional feasible start inside [a, b] with its known value f0 = f(x0) (saves an
// evaluation; the result then satisfies fx ≤ f0). Without it the first point is the golden
// point a + 0.381966 (b − a).
BrentResult MinimiseBrent(absl::FunctionRef<double(double)> f, double a, double b,
                          const BrentOptions& options = {},
                          std::optional<double> x0 = std::nullopt, double f0 = 0.0);

}  // namespace shellsmooth::optimise
