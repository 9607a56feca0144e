#include "core/optimise/nlopt_minimiser.h"

#include <nlopt.h>

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace shellsmooth::optimise {

namespace {

struct Context {
  absl::FunctionRef<double(std::span<const double>)>* f;
  int evaluations = 0;
  double best = 0.0;
  std::vector<double> best_x;
};

double Callback(unsigned n, const double* x, double* /*grad*/, void* data) {
  auto* ctx = static_cast<Context*>(data);
  const double v = (*ctx->f)(std::span<const double>(x, n));
  ++ctx->evaluations;
  if (v < ctx->best) {
    ctx->best = v;
    ctx->best_x.assign(x, x + n);
  }
  return v;
}

}  // namespace

const char* NloptMethodName(NloptMethod method) {
  switch (method) {
    case NloptMethod::kBobyqa: return "bobyqa";
    case NloptMethod::kCobyla: return "cobyla";
    case NloptMethod::kPraxis: return "praxis";
  }
  return "?";
}

absl::StatusOr<NloptResult> MinimiseNlopt(NloptMethod method,
                                          absl::FunctionRef<double(std::span<const double>)> f,
                                          std::span<const double> x0,
                                          std::span<const double> lower,
                                          std::span<const double> upper,
                                          const NloptOptions& options) {
  const size_t n = x0.size();
  if (n == 0 || lower.size() != n || upper.size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("MinimiseNlopt(", NloptMethodName(method),
                                                   "): x0, lower, upper must have the same "
                                                   "non-zero size"));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!(lower[i] <= x0[i] && x0[i] <= upper[i])) {
      return absl::InvalidArgumentError(absl::StrCat("MinimiseNlopt(", NloptMethodName(method),
                                                     "): x0[", i, "] outside its bounds"));
    }
  }
  nlopt_algorithm alg = NLOPT_LN_BOBYQA;
  if (method == NloptMethod::kCobyla) alg = NLOPT_LN_COBYLA;
  if (method == NloptMethod::kPraxis) alg = NLOPT_LN_PRAXIS;
  nlopt_opt opt = nlopt_create(alg, static_cast<unsigned>(n));
  if (opt == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("MinimiseNlopt: nlopt_create failed for ", NloptMethodName(method)));
  }
  Context ctx{&f, 0, 0.0, {}};
  std::vector<double> x(x0.begin(), x0.end());
  ctx.best = f(x0);
  ctx.best_x = x;
  nlopt_set_lower_bounds(opt, lower.data());
  nlopt_set_upper_bounds(opt, upper.data());
  nlopt_set_min_objective(opt, &Callback, &ctx);
  nlopt_set_xtol_abs1(opt, options.xtol_abs);
  nlopt_set_ftol_rel(opt, options.ftol_rel);
  nlopt_set_maxeval(opt, options.max_evaluations);
  if (options.initial_step > 0.0) nlopt_set_initial_step1(opt, options.initial_step);
  nlopt_srand(options.seed);  // reproducible PRAXIS (see the header)
  double fx = 0.0;
  const nlopt_result code = nlopt_optimize(opt, x.data(), &fx);
  nlopt_destroy(opt);
  if (code == NLOPT_INVALID_ARGS || code == NLOPT_OUT_OF_MEMORY) {
    return absl::InvalidArgumentError(absl::StrCat("MinimiseNlopt(", NloptMethodName(method),
                                                   "): NLopt refused the problem, code ",
                                                   static_cast<int>(code)));
  }
  NloptResult r;
  r.x = ctx.best_x;
  r.fx = ctx.best;
  r.evaluations = ctx.evaluations + 1;
  r.nlopt_code = static_cast<int>(code);
  return r;
}

}  // namespace shellsmooth::optimise
