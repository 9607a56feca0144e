// Coefficient matrices of Knupp's variational principles (paper Table 1, Eq. 14;
// docs/algorithms.md §2.2–2.3): the Euler–Lagrange equations of I[x] = ∬ H(g11, g12, g22) dξ dη
// written as T11 x_ξξ + T12 x_ξη + T22 x_ηη = 0, with x(ξ,η) = (u,v), a = x_ξ, b = x_η,
// g11 = a·a, g12 = a·b, g22 = b·b.
#pragma once

#include <Eigen/Core>

#include "core/common/types.h"

namespace shellsmooth {

// Weights of the variational principles (paper Table 1; defaults = paper §4.4).
struct KnuppWeights {
  double length = 1.0;               // Length squared, H = trG
  double area = 0.01;                // Area squared, H = detG (coupled; never alone)
  double orthogonality = 0.01;       // Orthogonality, H = g12² (coupled; never alone)
  double winslow = 0.0;              // Winslow, H = trG/√detG (uncoupled scalar form)
  double area_orthogonality = 0.0;   // Area–orthogonality, H = g11 g22 (coupled)
};

// The three 2×2 matrices of Eq. (14).
struct KnuppTMatrices {
  Eigen::Matrix2d t11 = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d t12 = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d t22 = Eigen::Matrix2d::Zero();
};

// Weighted sum of the principles' T matrices at a point with derivatives a = x_ξ, b = x_η
// (non-dimensional: uv divided by the reference length, so Area/Orthogonality keep their
// weight relative to Length). Length/Area/Orthogonality/Area–orthogonality are the exact
// Euler–Lagrange coefficients of their H. Winslow (H = trG/√detG, not the literal Table 1
// trG/detG, see docs/algorithms.md §0 item 3) is used in its uncoupled scalar form
// (g22, −2 g12, g11)·I scaled by 4/(g11+g22) — the exact T's divided by the common SPD factor
// M (tr G)/4, M = (2/J)(J Jᵀ)⁻¹ — so that it equals Length's 2I on an isotropic map; where
// J = a × b ≤ 0 (locally tangled) its weight goes to Length instead.
KnuppTMatrices ComputeKnuppTMatrices(const Vec2& a, const Vec2& b, const KnuppWeights& w);

// True when the weighted principles give scalar T matrices (multiples of I), so u and v
// decouple: only Length and Winslow have non-zero weights.
inline bool IsUncoupled(const KnuppWeights& w) {
  return w.area == 0.0 && w.orthogonality == 0.0 && w.area_orthogonality == 0.0;
}

}  // namespace shellsmooth
