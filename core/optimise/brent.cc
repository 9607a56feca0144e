#include "core/optimise/brent.h"

#include <algorithm>
#include <cmath>

namespace shellsmooth::optimise {

BrentResult MinimiseBrent(absl::FunctionRef<double(double)> f, double a, double b,
                          const BrentOptions& options, std::optional<double> x0, double f0) {
  constexpr double kCGold = 0.3819660112501051;
  BrentResult result;
  if (!(a < b)) {
    result.x = a;
    result.fx = f(a);
    result.evaluations = 1;
    result.converged = true;
    return result;
  }
  double x, fx;
  if (x0.has_value() && *x0 >= a && *x0 <= b) {
    x = *x0;
    fx = f0;
  } else {
    x = a + kCGold * (b - a);
    fx = f(x);
    ++result.evaluations;
  }
  double w = x, v = x, fw = fx, fv = fx;
  double d = 0.0, e = 0.0;  // last step, step before last
  while (result.evaluations < options.max_evaluations) {
    const double xm = 0.5 * (a + b);
    const double tol1 = options.xtol_rel * std::abs(x) + options.xtol_abs;
    const double tol2 = 2.0 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (b - a)) {
      result.converged = true;
      break;
    }
    bool golden = true;
    if (std::abs(e) > tol1) {
      // Parabola through x, w, v.
      double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double etemp = e;
      e = d;
      // Finite values only (barrier values of 1e30 make p/q meaningless but finite; an inf
      // makes them NaN and the comparisons below false, which selects the golden step).
      if (std::abs(p) < std::abs(0.5 * q * etemp) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = xm >= x ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm ? a : b) - x;
      d = kCGold * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + (d >= 0.0 ? tol1 : -tol1);
    const double fu = f(u);
    ++result.evaluations;
    if (fu <= fx) {
      if (u >= x) a = x; else b = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  result.x = x;
  result.fx = fx;
  return result;
}

}  // namespace shellsmooth::optimise
