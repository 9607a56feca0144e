// Single-node moves of the local stage, the paper's Algorithm 3 (core/optimise/local_smoother.h):
// a face node by Powell (or NLopt) in uv over its projected one-ring, put back on its face; a
// curve node by Brent (or NLopt) along the line or circle through its chain neighbours, put
// back on its curve polyline strictly between them. A candidate beyond the node's move limit is
// refused (LocalSmoothOptions::move_limit).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

#include "absl/functional/function_ref.h"
#include "core/optimise/local_smoother_state.h"

namespace shellsmooth::local_smoothing {
namespace {

// Arc-length window of a curve node: a candidate at arc length s must lie strictly between
// its chain neighbours at s_prev and s_next (on a closed curve, on the side of the node).
struct ArcWindow {
  double length = 0.0, s_prev = 0.0, s_next = 0.0;
  bool closed = false, forward = true;

  double Mod(double s) const { return s - length * std::floor(s / length); }
  bool Between(double s) const {
    if (!closed) return (s - s_prev) * (s_next - s) > 0.0;
    if (forward) {
      const double d = Mod(s - s_prev);
      return d > 0.0 && d < Mod(s_next - s_prev);
    }
    const double d = Mod(s_prev - s);
    return d > 0.0 && d < Mod(s_prev - s_next);
  }
};

ArcWindow MakeArcWindow(const CurveLocator& curve, double s_prev, double s_next, double s_node) {
  ArcWindow w;
  w.length = curve.Length();
  w.s_prev = s_prev;
  w.s_next = s_next;
  w.closed = curve.closed();
  if (w.closed) w.forward = w.Mod(s_node - s_prev) < w.Mod(s_next - s_prev);
  return w;
}

// Parametrisation x(t), t ∈ [0, t_end], of a curve node's search line: the circle through
// prev / node / next, or the straight line prev → next when they are nearly collinear
// (|a×b|/(|a||b|) < 1e-3) or the circle is degenerate. t0: the node.
struct LocalCurve {
  bool straight = false;
  Vec3 pp = Vec3::Zero(), centre = Vec3::Zero(), u1 = Vec3::Zero(), u2 = Vec3::Zero(),
       dir = Vec3::Zero();
  double radius = 0.0, t_end = 0.0, t0 = 0.0;

  Vec3 PointAt(double t) const {
    if (straight) return pp + t * dir;
    return centre + radius * (std::cos(t) * u1 + std::sin(t) * u2);
  }
};

// False when prev and next coincide.
bool FitLocalCurve(const Vec3& pp, const Vec3& p, const Vec3& pn, LocalCurve& c) {
  c.pp = pp;
  const Vec3 a = pp - p, b = pn - p;
  const double sin_ab = a.cross(b).norm() / std::max(a.norm() * b.norm(), 1e-300);
  c.straight = sin_ab < 1e-3;
  if (!c.straight) {
    const Vec3 axb = a.cross(b);
    c.centre =
        p + (a.squaredNorm() * b - b.squaredNorm() * a).cross(axb) / (2.0 * axb.squaredNorm());
    c.radius = (pp - c.centre).norm();
    const Vec3 nh = (p - pp).cross(pn - p).normalized();
    c.u1 = (pp - c.centre) / c.radius;
    c.u2 = nh.cross(c.u1);
    auto angle = [&](const Vec3& x) {
      double t = std::atan2((x - c.centre).dot(c.u2), (x - c.centre).dot(c.u1));
      if (t < 0.0) t += 2.0 * std::numbers::pi;
      return t;
    };
    c.t_end = angle(pn);
    c.t0 = angle(p);
    if (!(c.t0 > 0.0 && c.t0 < c.t_end) || !(c.radius > 0.0)) c.straight = true;
  }
  if (c.straight) {
    c.t_end = (pn - pp).norm();
    if (!(c.t_end > 0.0)) return false;
    c.dir = (pn - pp) / c.t_end;
    c.t0 = std::clamp((p - pp).dot(c.dir), 0.0, c.t_end);
  }
  return true;
}

// Minimises objective(t) on (lo, hi) from t0 (scale: t units per local size) with the
// settings' optimiser; false when NLopt fails.
bool MinimiseOnInterval(const LocalOptimiserSettings& settings, optimise::NloptMethod method,
                        absl::FunctionRef<double(double)> objective, double t0, double lo,
                        double hi, double scale, double& t_best, double& f_best) {
  if (settings.optimiser == LocalOptimiser::kPowellBrent) {
    optimise::BrentOptions bo = settings.brent;
    bo.xtol_abs *= scale;
    const double f0 = objective(t0);
    const optimise::BrentResult r = optimise::MinimiseBrent(objective, lo, hi, bo, t0, f0);
    t_best = r.x;
    f_best = r.fx;
    return true;
  }
  optimise::NloptOptions no = settings.nlopt;
  no.xtol_abs *= scale;
  no.initial_step = 0.25 * scale;
  const std::array<double, 1> x0{t0}, l{lo}, u{hi};
  auto res = optimise::MinimiseNlopt(
      method, [&](std::span<const double> x) { return objective(x[0]); }, x0, l, u, no);
  if (!res.ok()) return false;
  t_best = res->x[0];
  f_best = res->fx;
  return true;
}

// Minimises objective(uv) from uv = 0 over `polygon` (Powell with its exact line intervals) or
// over the bounding box of the one-ring `ring` in uv (NLopt); h: the local size. False when
// NLopt fails.
bool MinimiseInUv(const LocalOptimiserSettings& settings, optimise::NloptMethod method,
                  const optimise::SearchPolygon& polygon,
                  const std::vector<Smoother::RingElement>& ring,
                  absl::FunctionRef<double(const Vec2&)> objective,
                  absl::FunctionRef<Vec2(const Vec3&)> uv_of, double h, Vec2& best,
                  double& f_best) {
  if (settings.optimiser == LocalOptimiser::kPowellBrent) {
    const optimise::PowellResult r = optimise::MinimisePowell(
        objective, Vec2::Zero(),
        [&](const Vec2& q, const Vec2& d) { return polygon.LineInterval(q, d); },
        {Vec2(h, 0.0), Vec2(0.0, h)}, settings.powell);
    best = r.x;
    f_best = r.fx;
    return true;
  }
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Smoother::RingElement& r : ring) {
    for (int k = 0; k < r.nc; ++k) {
      lo = lo.cwiseMin(uv_of(r.c[k]));
      hi = hi.cwiseMax(uv_of(r.c[k]));
    }
  }
  optimise::NloptOptions no = settings.nlopt;
  no.xtol_abs *= h;
  no.initial_step = 0.25 * h;
  const std::array<double, 2> x0{0.0, 0.0}, l{lo.x(), lo.y()}, u{hi.x(), hi.y()};
  auto res = optimise::MinimiseNlopt(
      method, [&](std::span<const double> x) { return objective(Vec2(x[0], x[1])); }, x0, l, u, no);
  if (!res.ok()) return false;
  best = Vec2(res->x[0], res->x[1]);
  f_best = res->fx;
  return true;
}

}  // namespace

double Smoother::LocalSize() const {
  double s = 0.0;
  int n = 0;
  for (const RingElement& r : ring_state_) {
    for (int k = 0; k < r.nc; ++k) {
      s += (r.c[(k + 1) % r.nc] - r.c[k]).norm();
      ++n;
    }
  }
  return n > 0 ? s / n : 0.0;
}

// Angle-weighted normal: each element's corner normal at p, weighted by the corner angle,
// oriented by the element's reference normal; e1: the first ring neighbour's direction
// projected onto the tangent plane.
bool Smoother::TangentFrame(const Vec3& p, Vec3& e1, Vec3& e2) const {
  Vec3 normal = Vec3::Zero();
  for (const RingElement& r : ring_state_) {
    const Vec3 a = r.c[(r.corner + 1) % r.nc] - p;
    const Vec3 b = r.c[(r.corner + r.nc - 1) % r.nc] - p;
    Vec3 cn = a.cross(b);
    const double len = cn.norm();
    if (len <= 0.0) continue;
    cn /= len;
    if (cn.dot(normals_[r.e]) < 0.0) cn = -cn;
    const double angle = std::atan2(len, a.dot(b));
    normal += angle * cn;
  }
  if (normal.norm() <= 0.0) return false;
  normal.normalize();
  const Vec3 x1 = ring_state_[0].c[(ring_state_[0].corner + 1) % ring_state_[0].nc] - p;
  e1 = x1 - x1.dot(normal) * normal;
  if (e1.norm() <= 0.0) return false;
  e1.normalize();
  e2 = normal.cross(e1);
  return true;
}

// Returns true when the node moved.
bool Smoother::OptimiseFaceNode(int32_t node) {
  if (fixed_[node]) return false;
  NodeLocation& loc = binding_.mutable_locations()[node];
  const FaceLocator* face = binding_.geometry().index.face(loc.entity);
  if (face == nullptr) return false;
  PrepareRing(node);
  if (ring_state_.empty()) return false;
  const Vec3 p = mesh_.xyz[node];
  const double f_old = Evaluate(p);
  if (f_old >= kBarrier) return false;
  Vec3 e1, e2;
  if (!TangentFrame(p, e1, e2)) return false;
  auto uv_of = [&](const Vec3& x) { return Vec2((x - p).dot(e1), (x - p).dot(e2)); };
  polygon_.Clear();
  polygon_.SetCentre(p);
  for (const RingElement& r : ring_state_) {
    for (int j = 1; j + 1 < r.nc; ++j) {
      const Vec3& a = r.c[(r.corner + j) % r.nc];
      const Vec3& b = r.c[(r.corner + j + 1) % r.nc];
      polygon_.AddTriangle(uv_of(a), a, uv_of(b), b);
    }
  }
  const double h = LocalSize();
  if (!(h > 0.0)) return false;
  auto locate = [&](const Vec2& uv) -> std::optional<FacePoint> {
    const std::optional<Vec3> x = polygon_.Map(uv);
    if (!x) return std::nullopt;
    return face->Closest(*x, loc.facet);
  };
  auto objective = [&](const Vec2& uv) {
    const std::optional<FacePoint> fp = locate(uv);
    return fp && WithinLimitAt(node, fp->point) ? Evaluate(fp->point) : kBarrier;
  };
  Vec2 best = Vec2::Zero();
  double f_best = kBarrier;
  if (!MinimiseInUv(settings_, NloptMethodOf(), polygon_, ring_state_, objective, uv_of, h, best,
                    f_best)) {
    return false;
  }
  if (!Accept(f_best, f_old)) return false;
  const std::optional<FacePoint> fp = locate(best);
  if (!fp || !WithinLimitAt(node, fp->point) || Evaluate(fp->point) != f_best) return false;
  mesh_.xyz[node] = fp->point;
  Touch(node);
  loc.facet = fp->facet;
  loc.bary = fp->bary;
  loc.distance = 0.0;
  return true;
}

optimise::NloptMethod Smoother::NloptMethodOf() const {
  switch (settings_.optimiser) {
    case LocalOptimiser::kNloptCobyla:
      return optimise::NloptMethod::kCobyla;
    case LocalOptimiser::kNloptPraxis:
      return optimise::NloptMethod::kPraxis;
    default:
      return optimise::NloptMethod::kBobyqa;
  }
}

double Smoother::ArcOf(const CurveLocator& curve, int curve_index, int32_t node,
                       int32_t hint) const {
  const NodeLocation& l = binding_.locations()[node];
  if (l.dim == EntityDim::kCurve && l.entity == curve_index) {
    return curve.ArcLength(l.segment, l.tau);
  }
  const CurvePoint cp = curve.ClosestNear(mesh_.xyz[node], hint, 1e300);
  return curve.ArcLength(cp.segment, cp.tau);
}

// Returns true when the node moved.
bool Smoother::OptimiseEdgeNode(int32_t node) {
  if (fixed_[node]) return false;
  const int32_t prev = prev_[node], next = next_[node];
  if (prev < 0 || next < 0) return false;
  NodeLocation& loc = binding_.mutable_locations()[node];
  const CurveLocator* curve = binding_.geometry().index.curve(loc.entity);
  if (curve == nullptr) return false;
  PrepareRing(node);
  if (ring_state_.empty()) return false;
  const Vec3 p = mesh_.xyz[node], pp = mesh_.xyz[prev], pn = mesh_.xyz[next];
  const double f_old = Evaluate(p);
  if (f_old >= kBarrier) return false;
  const double h = LocalSize();
  // Arc-length order: the candidate must stay strictly between prev and next.
  const double s_prev = ArcOf(*curve, loc.entity, prev, loc.segment);
  const double s_next = ArcOf(*curve, loc.entity, next, loc.segment);
  const double s_node = curve->ArcLength(loc.segment, loc.tau);
  const ArcWindow window = MakeArcWindow(*curve, s_prev, s_next, s_node);
  LocalCurve line;
  if (!FitLocalCurve(pp, p, pn, line)) return false;
  const double scale = line.straight ? h : h / line.radius;  // t units per local size
  const double eps = 1e-3 * line.t_end;
  const double lo = eps, hi = line.t_end - eps;
  if (!(hi > lo)) return false;
  const double t0 = std::clamp(line.t0, lo, hi);
  auto locate = [&](double t) { return curve->ClosestNear(line.PointAt(t), loc.segment, h); };
  auto objective = [&](double t) {
    const CurvePoint cp = locate(t);
    const double s = curve->ArcLength(cp.segment, cp.tau);
    if (!window.Between(s) || !WithinLimitOnCurve(node, loc.entity, *curve, s, cp.point)) {
      return kBarrier;
    }
    return Evaluate(cp.point);
  };
  double t_best = t0, f_best = kBarrier;
  if (!MinimiseOnInterval(settings_, NloptMethodOf(), objective, t0, lo, hi, scale, t_best,
                          f_best)) {
    return false;
  }
  if (!Accept(f_best, f_old)) return false;
  const CurvePoint cp = locate(t_best);
  const double s_best = curve->ArcLength(cp.segment, cp.tau);
  if (!window.Between(s_best) || !WithinLimitOnCurve(node, loc.entity, *curve, s_best, cp.point) ||
      Evaluate(cp.point) != f_best) {
    return false;
  }
  mesh_.xyz[node] = cp.point;
  Touch(node);
  loc.segment = cp.segment;
  loc.tau = cp.tau;
  loc.distance = 0.0;
  return true;
}

}  // namespace shellsmooth::local_smoothing
