#include "core/param/boundary_polygon.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace shellsmooth {
namespace {

// Point at fraction t ∈ [0, 1] from p to q: on the chord when half_angle == 0, else on the
// circular arc through p and q bulging to the right of p→q (outward for a counter-clockwise
// polygon) whose tangents deviate from the chord by `half_angle` at both ends.
Vec2 PointOnSide(const Vec2& p, const Vec2& q, double t, double half_angle) {
  if (half_angle <= 0.0) return p + t * (q - p);
  const Vec2 chord = q - p;
  const double c = chord.norm();
  if (!(c > 0.0)) return p;
  const Vec2 d = chord / c;
  const Vec2 n(d.y(), -d.x());  // right of p→q
  const double rho = c / (2.0 * std::sin(half_angle));
  const Vec2 centre = 0.5 * (p + q) - n * (rho * std::cos(half_angle));
  const double psi = -half_angle + 2.0 * half_angle * t;
  return centre + rho * (n * std::cos(psi) + d * std::sin(psi));
}

// Exterior angle of the closed polygon `p` at vertex j (positive when turning left).
double ExteriorAngle(const std::vector<Vec2>& p, int j) {
  const int m = static_cast<int>(p.size());
  const Vec2 a = p[static_cast<size_t>(j)] - p[static_cast<size_t>((j + m - 1) % m)];
  const Vec2 b = p[static_cast<size_t>((j + 1) % m)] - p[static_cast<size_t>(j)];
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
}

// Convex polygon from the corners' turning angles and the sides' 3D lengths: exterior angles are
// the turns clamped to ≥ kMinTurn and scaled to sum 2π; side lengths L_j are adjusted to close
// the polygon with the least weighted change, min Σ (l_j − L_j)² / L_j subject to Σ l_j t_j = 0
// (t_j the side directions), l = L − D Tᵀ (T D Tᵀ)⁻¹ T L with D = diag(L). Fails (false) when
// the turns are missing or degenerate, an exterior angle reaches π, or a side would shrink below
// a fifth of its length.
bool TurningPolygon(const std::vector<double>& lengths, const std::vector<double>* turns,
                    std::vector<Vec2>& corner_uv) {
  constexpr double kMinTurn = 5.0 * std::numbers::pi / 180.0;
  const int m = static_cast<int>(lengths.size());
  if (turns == nullptr || static_cast<int>(turns->size()) != m || m < 3) return false;
  std::vector<double> ext(static_cast<size_t>(m));
  double sum = 0.0;
  for (int j = 0; j < m; ++j) {
    ext[static_cast<size_t>(j)] = std::max((*turns)[static_cast<size_t>(j)], kMinTurn);
    sum += ext[static_cast<size_t>(j)];
  }
  Eigen::Matrix2Xd t(2, m);
  double phi = 0.0;
  for (int j = 0; j < m; ++j) {
    ext[static_cast<size_t>(j)] *= 2.0 * std::numbers::pi / sum;
    if (ext[static_cast<size_t>(j)] >= 0.9 * std::numbers::pi) return false;
    if (j > 0) phi += ext[static_cast<size_t>(j)];  // side 0 leaves corner 0 along +u
    t.col(j) = Vec2(std::cos(phi), std::sin(phi));
  }
  Eigen::VectorXd l0(m);
  for (int j = 0; j < m; ++j) l0[j] = lengths[static_cast<size_t>(j)];
  if (!(l0.minCoeff() > 0.0)) return false;
  const Eigen::Matrix2d tdt = t * l0.asDiagonal() * t.transpose();
  if (!(std::abs(tdt.determinant()) > 1e-12 * tdt.squaredNorm())) return false;
  const Eigen::VectorXd l =
      l0 - l0.asDiagonal() * t.transpose() * tdt.inverse() * (t * l0);
  for (int j = 0; j < m; ++j) {
    if (!(l[j] > 0.2 * l0[j])) return false;
  }
  corner_uv.assign(static_cast<size_t>(m), Vec2::Zero());
  for (int j = 1; j < m; ++j) {
    corner_uv[static_cast<size_t>(j)] = corner_uv[static_cast<size_t>(j - 1)] + l[j - 1] * t.col(j - 1);
  }
  return true;
}

}  // namespace

BoundaryShape BoundaryShapeFor(int num_corners) {
  if (num_corners == 4) return BoundaryShape::kRectangle;
  if (num_corners == 3 || num_corners >= 5) return BoundaryShape::kInscribedPolygon;
  return BoundaryShape::kCircle;
}

std::vector<Vec2> LayoutBoundaryPolygon(const std::vector<double>& arc, double length,
                                        const std::vector<int>& corners,
                                        const std::vector<bool>& bow, double sagitta,
                                        const std::vector<double>* corner_turns) {
  const int n = static_cast<int>(arc.size());
  std::vector<Vec2> uv(static_cast<size_t>(n), Vec2::Zero());
  const int m = static_cast<int>(corners.size());
  const BoundaryShape shape = BoundaryShapeFor(m);
  const double radius = length / (2.0 * std::numbers::pi);

  if (shape == BoundaryShape::kCircle) {
    for (int k = 0; k < n; ++k) {
      const double phi = 2.0 * std::numbers::pi * arc[static_cast<size_t>(k)] / length;
      uv[static_cast<size_t>(k)] = radius * Vec2(std::cos(phi), std::sin(phi));
    }
    return uv;
  }

  // Arc length of the cyclic interval from position a to position b.
  auto arc_between = [&](int a, int b) {
    const double d = arc[static_cast<size_t>(b)] - arc[static_cast<size_t>(a)];
    return b > a ? d : d + length;
  };
  std::vector<double> side_length(static_cast<size_t>(m));
  for (int j = 0; j < m; ++j) {
    side_length[static_cast<size_t>(j)] =
        arc_between(corners[static_cast<size_t>(j)], corners[static_cast<size_t>((j + 1) % m)]);
  }

  std::vector<Vec2> corner_uv(static_cast<size_t>(m));
  std::vector<double> half_angle(static_cast<size_t>(m), 0.0);
  const double bow_angle = 2.0 * std::atan(2.0 * sagitta);
  if (shape == BoundaryShape::kRectangle) {
    const double w = 0.5 * (side_length[0] + side_length[2]);
    const double h = 0.5 * (side_length[1] + side_length[3]);
    corner_uv = {Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)};
    for (int j = 0; j < m; ++j) {
      if (bow[static_cast<size_t>(j)]) half_angle[static_cast<size_t>(j)] = bow_angle;
    }
  } else if (TurningPolygon(side_length, corner_turns, corner_uv)) {
    for (int j = 0; j < m; ++j) {
      if (!bow[static_cast<size_t>(j)]) continue;
      const double ext = std::min(ExteriorAngle(corner_uv, j), ExteriorAngle(corner_uv, (j + 1) % m));
      half_angle[static_cast<size_t>(j)] = std::min(bow_angle, 0.25 * ext);
    }
  } else {
    const double s0 = arc[static_cast<size_t>(corners[0])];
    for (int j = 0; j < m; ++j) {
      const double phi =
          2.0 * std::numbers::pi * (arc[static_cast<size_t>(corners[static_cast<size_t>(j)])] - s0) /
          length;
      corner_uv[static_cast<size_t>(j)] = radius * Vec2(std::cos(phi), std::sin(phi));
    }
    for (int j = 0; j < m; ++j) {
      if (!bow[static_cast<size_t>(j)]) continue;
      const double central = 2.0 * std::numbers::pi * side_length[static_cast<size_t>(j)] / length;
      half_angle[static_cast<size_t>(j)] = std::min(bow_angle, 0.25 * central);
    }
  }

  for (int j = 0; j < m; ++j) {
    const int a = corners[static_cast<size_t>(j)];
    const int b = corners[static_cast<size_t>((j + 1) % m)];
    const Vec2& p = corner_uv[static_cast<size_t>(j)];
    const Vec2& q = corner_uv[static_cast<size_t>((j + 1) % m)];
    const int count = (b - a + n) % n;  // positions a .. b-1 belong to side j here
    const double len = side_length[static_cast<size_t>(j)];
    for (int i = 0; i < count; ++i) {
      const int k = (a + i) % n;
      const double t = len > 0.0 ? arc_between(a, k) / len : static_cast<double>(i) / count;
      uv[static_cast<size_t>(k)] =
          i == 0 ? p : PointOnSide(p, q, t, half_angle[static_cast<size_t>(j)]);
    }
  }
  return uv;
}

int CommonSide(int a, int b, int n, const std::vector<int>& corners) {
  const int m = static_cast<int>(corners.size());
  if (m < 3) return -1;
  for (int j = 0; j < m; ++j) {
    const int start = corners[static_cast<size_t>(j)];
    const int span = (corners[static_cast<size_t>((j + 1) % m)] - start + n) % n;
    const int oa = (a - start + n) % n;
    const int ob = (b - start + n) % n;
    if (oa <= span && ob <= span) return j;
  }
  return -1;
}

}  // namespace shellsmooth
