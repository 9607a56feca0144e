// Direct solve of the sparse square systems of the parametrisation (docs/algorithms.md §5.1,
// step 2).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "absl/status/statusor.h"

namespace shellsmooth {

// Solves a · X = rhs for square `a` (n × n, column major, compressed) and `rhs` (n × k).
// Systems with n < `superlu_min_unknowns` use Eigen::SparseLU; larger ones SuperLU (dgssv)
// called directly with an approximate-minimum-degree ordering of the symmetrised pattern
// (Eigen::AMDOrdering) and near-diagonal pivoting — meant for structurally symmetric, diagonally
// dominant matrices such as a Tutte/Floater system (Eigen's SuperLU wrapper forces COLAMD).
// Errors: INTERNAL when the factorisation fails (singular matrix) or the result is not finite.
absl::StatusOr<Eigen::MatrixXd> SolveSparse(const Eigen::SparseMatrix<double>& a,
                                            const Eigen::MatrixXd& rhs, int superlu_min_unknowns);

}  // namespace shellsmooth
