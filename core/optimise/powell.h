// Powell's direction-set method in 2D with exact feasible line intervals (docs/algorithms.md §4.1,
// §4.3; Numerical Recipes 3rd ed. §10.7; SciPy `_minimize_powell` with bounds): every line
// search runs the bounded Brent (brent.h) on the λ-interval that keeps p + λ d inside the
// feasible region, which the caller gives as a callback (e.g. SearchPolygon::LineInterval).
//
// Extreme barrier: f may return a huge value outside the constraints; the start point must be
// feasible. The result is never worse than the start.
#pragma once

#include <array>
#include <utility>

#include "absl/functional/function_ref.h"
#include "core/common/types.h"
#include "core/optimise/brent.h"

namespace shellsmooth::optimise {

struct PowellOptions {
  int max_iterations = 6;      // outer Powell iterations
  double ftol = 1e-6;          // stop when 2(f0 − fn) ≤ ftol (|f0| + |fn|) + 1e-25
  int max_evaluations = 200;   // over all line searches
  BrentOptions line;           // the line searches (tolerances in units of λ)
};

struct PowellResult {
  Vec2 x = Vec2::Zero();
  double fx = 0.0;
  int evaluations = 0;  // calls of f (f(x0) counted)
  int iterations = 0;
};

// Feasible interval of λ for the line p + λ d: returns (λ_min ≤ 0, λ_max ≥ 0).
using LineIntervalFn = absl::FunctionRef<std::pair<double, double>(const Vec2& p, const Vec2& d)>;

// Minimises f from the feasible start x0 with initial directions `directions` (e.g. the axes
// scaled by the local size, so that λ tolerances are relative to that size).
PowellResult MinimisePowell(absl::FunctionRef<double(const Vec2&)> f, const Vec2& x0,
                            LineIntervalFn interval,
                            const std::array<Vec2, 2>& directions = {Vec2(1.0, 0.0),
                                                                     Vec2(0.0, 1.0)},
                            const PowellOptions& options = {});

// Interval of λ keeping lo ≤ p + λ d ≤ hi componentwise (p inside the box); (0, 0) for d = 0.
std::pair<double, double> BoxLineInterval(const Vec2& lo, const Vec2& hi, const Vec2& p,
                                          const Vec2& d);

}  // namespace shellsmooth::optimise
