#include "core/optimise/powell.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shellsmooth::optimise {

std::pair<double, double> BoxLineInterval(const Vec2& lo, const Vec2& hi, const Vec2& p,
                                          const Vec2& d) {
  double lmin = -std::numeric_limits<double>::infinity();
  double lmax = std::numeric_limits<double>::infinity();
  bool any = false;
  for (int i = 0; i < 2; ++i) {
    if (d[i] == 0.0) continue;
    any = true;
    double l1 = (lo[i] - p[i]) / d[i], l2 = (hi[i] - p[i]) / d[i];
    if (l1 > l2) std::swap(l1, l2);
    lmin = std::max(lmin, l1);
    lmax = std::min(lmax, l2);
  }
  if (!any) return {0.0, 0.0};
  return {std::min(lmin, 0.0), std::max(lmax, 0.0)};
}

PowellResult MinimisePowell(absl::FunctionRef<double(const Vec2&)> f, const Vec2& x0,
                            LineIntervalFn interval, const std::array<Vec2, 2>& directions,
                            const PowellOptions& options) {
  PowellResult r;
  r.x = x0;
  r.fx = f(x0);
  r.evaluations = 1;
  std::array<Vec2, 2> dir = directions;

  // Line minimisation from r.x along d on its feasible interval; updates r.x / r.fx.
  auto line = [&](const Vec2& d) {
    const auto [lmin, lmax] = interval(r.x, d);
    if (!(lmax > lmin)) return;
    const Vec2 p = r.x;
    BrentOptions bo = options.line;
    bo.max_evaluations = std::min(bo.max_evaluations, options.max_evaluations - r.evaluations);
    if (bo.max_evaluations <= 0) return;
    const BrentResult b = MinimiseBrent([&](double l) { return f(p + l * d); }, lmin, lmax, bo,
                                        0.0, r.fx);
    r.evaluations += b.evaluations;
    if (b.fx < r.fx) {
      r.x = p + b.x * d;
      r.fx = b.fx;
    }
  };

  for (r.iterations = 0; r.iterations < options.max_iterations; ++r.iterations) {
    const Vec2 p0 = r.x;
    const double f0 = r.fx;
    int ibig = 0;
    double del = 0.0;
    for (int i = 0; i < 2; ++i) {
      const double before = r.fx;
      line(dir[i]);
      if (before - r.fx > del) {
        del = before - r.fx;
        ibig = i;
      }
    }
    if (2.0 * (f0 - r.fx) <= options.ftol * (std::abs(f0) + std::abs(r.fx)) + 1e-25) break;
    if (r.evaluations >= options.max_evaluations) break;
    // Extrapolated point and the direction-replacement test (NR 10.7).
    const Vec2 pe = 2.0 * r.x - p0;
    const Vec2 dnew = r.x - p0;
    if (interval(r.x, dnew).second < 1.0) continue;  // the extrapolated point is not feasible
    const double fe = f(pe);
    ++r.evaluations;
    if (fe < f0) {
      const double t = 2.0 * (f0 - 2.0 * r.fx + fe) * (f0 - r.fx - del) * (f0 - r.fx - del) -
                       del * (f0 - fe) * (f0 - fe);
      if (t < 0.0) {
        line(dnew);
        dir[ibig] = dir[1];
        dir[1] = dnew;
      }
    }
  }
  return r;
}

}  // namespace shellsmooth::optimise
