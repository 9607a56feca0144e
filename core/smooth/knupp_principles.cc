#include "core/smooth/knupp_principles.h"

namespace shellsmooth {

using Mat2 = Eigen::Matrix2d;

// docs/algorithms.md §2.3, weighted sum.
KnuppTMatrices ComputeKnuppTMatrices(const Vec2& a, const Vec2& b, const KnuppWeights& w) {
  const double g11 = a.dot(a), g12 = a.dot(b), g22 = b.dot(b);
  const Mat2 id = Mat2::Identity();
  KnuppTMatrices t;
  double length = w.length;
  if (w.winslow != 0.0) {
    const double jac = a.x() * b.y() - a.y() * b.x();
    const double trace = g11 + g22;
    if (jac > 0.0 && trace > 0.0) {
      // Uncoupled Winslow (g22, −2 g12, g11), scaled to equal Length's 2I on an isotropic map.
      const double s = w.winslow * 4.0 / trace;
      t.t11 += s * g22 * id;
      t.t12 += -2.0 * s * g12 * id;
      t.t22 += s * g11 * id;
    } else {
      length += w.winslow;  // tangled locally: 1/J is meaningless (algorithms.md §2.5)
    }
  }
  if (length != 0.0) {
    t.t11 += 2.0 * length * id;
    t.t22 += 2.0 * length * id;
  }
  const Mat2 ab = a * b.transpose() + b * a.transpose();
  if (w.area != 0.0) {
    t.t11 += 2.0 * w.area * (g22 * id - b * b.transpose());
    t.t22 += 2.0 * w.area * (g11 * id - a * a.transpose());
    t.t12 += w.area * (-4.0 * g12 * id + 2.0 * ab);
  }
  if (w.orthogonality != 0.0) {
    t.t11 += 2.0 * w.orthogonality * (b * b.transpose());
    t.t22 += 2.0 * w.orthogonality * (a * a.transpose());
    t.t12 += w.orthogonality * (4.0 * g12 * id + 2.0 * ab);
  }
  if (w.area_orthogonality != 0.0) {
    t.t11 += 2.0 * w.area_orthogonality * g22 * id;
    t.t22 += 2.0 * w.area_orthogonality * g11 * id;
    t.t12 += 4.0 * w.area_orthogonality * ab;
  }
  return t;
}

}  // namespace shellsmooth
