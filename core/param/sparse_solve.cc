#include "core/param/sparse_solve.h"

#include <Eigen/OrderingMethods>
#include <Eigen/SparseLU>
#include <vector>

#include "absl/strings/str_format.h"

extern "C" {
#include <slu_ddefs.h>
}
// SuperLU defines these as macros; they would clash with later code.
#undef EMPTY
#undef TRUE
#undef FALSE

namespace shellsmooth {
namespace {

absl::StatusOr<Eigen::MatrixXd> SolveSuperLU(const Eigen::SparseMatrix<double>& a,
                                             const Eigen::MatrixXd& rhs) {
  const int n = static_cast<int>(a.rows());
  const int nrhs = static_cast<int>(rhs.cols());
  // Fill-reducing ordering: AMD of the pattern of Aᵀ + A; SuperLU wants old → new.
  Eigen::AMDOrdering<int> amd;
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> pinv;
  amd(a, pinv);
  std::vector<int> perm_c(static_cast<size_t>(n)), perm_r(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) perm_c[static_cast<size_t>(pinv.indices()[i])] = i;

  // SuperLU takes non-const pointers; it does not modify A's arrays.
  std::vector<double> values(a.valuePtr(), a.valuePtr() + a.nonZeros());
  std::vector<int> rows(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros());
  std::vector<int> cols(a.outerIndexPtr(), a.outerIndexPtr() + n + 1);
  Eigen::MatrixXd x = rhs;

  SuperMatrix sa, sb, sl, su;
  dCreate_CompCol_Matrix(&sa, n, n, static_cast<int>(a.nonZeros()), values.data(), rows.data(),
                         cols.data(), SLU_NC, SLU_D, SLU_GE);
  dCreate_Dense_Matrix(&sb, n, nrhs, x.data(), n, SLU_DN, SLU_D, SLU_GE);
  superlu_options_t options;
  set_default_options(&options);
  options.ColPerm = MY_PERMC;
  options.SymmetricMode = YES;
  options.DiagPivotThresh = 0.01;
  options.Equil = NO;
  options.PrintStat = NO;
  SuperLUStat_t stat;
  StatInit(&stat);
  int info = 0;
  dgssv(&options, &sa, perm_c.data(), perm_r.data(), &sl, &su, &sb, &stat, &info);
  StatFree(&stat);
  Destroy_SuperMatrix_Store(&sa);
  Destroy_SuperMatrix_Store(&sb);
  if (info == 0) {
    Destroy_SuperNode_Matrix(&sl);
    Destroy_CompCol_Matrix(&su);
  }
  if (info != 0) {
    return absl::InternalError(absl::StrFormat("SuperLU factorisation failed (info %d)", info));
  }
  return x;
}

}  // namespace

absl::StatusOr<Eigen::MatrixXd> SolveSparse(const Eigen::SparseMatrix<double>& a,
                                            const Eigen::MatrixXd& rhs,
                                            int superlu_min_unknowns) {
  Eigen::MatrixXd x;
  if (a.rows() >= superlu_min_unknowns) {
    absl::StatusOr<Eigen::MatrixXd> r = SolveSuperLU(a, rhs);
    if (!r.ok()) return r.status();
    x = *std::move(r);
  } else {
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(a);
    if (lu.info() != Eigen::Success) {
      return absl::InternalError("sparse LU factorisation failed (singular matrix)");
    }
    x = lu.solve(rhs);
  }
  if (!x.allFinite()) return absl::InternalError("non-finite solution of the sparse system");
  return x;
}

}  // namespace shellsmooth
