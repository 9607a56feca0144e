#include "core/optimise/local_smoother.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/optimise/search_polygon.h"
#include "core/quality/metrics.h"
#include "core/quality/reference_normals.h"

namespace shellsmooth {

using quality::Metric;

double MetricValue(Metric m, quality::Corners p, const Vec3& n_ref) {
  switch (m) {
    case Metric::kDistortion: return quality::Distortion(p, n_ref);
    case Metric::kTaper: return quality::Taper(p);
    case Metric::kSkew: return quality::Skew(p);
    case Metric::kWarp: return quality::Warp(p);
    case Metric::kMinAngle: return quality::MinAngle(p, n_ref);
    case Metric::kMaxAngle: return quality::MaxAngle(p, n_ref);
    case Metric::kAspectRatio: return quality::AspectRatio(p);
    case Metric::kScaledJacobian: return quality::ScaledJacobian(p);
    case Metric::kMinEdgeLength: return quality::MinEdgeLength(p);
  }
  return 0.0;
}

namespace {

constexpr double kBarrier = 1e30;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool Applies(Metric m, int corners) { return corners == 4 || quality::AppliesToTriangles(m); }

int Corners(const std::array<int32_t, 4>& en) { return en[3] >= 0 ? 4 : 3; }

// Badness b ≥ 0 of a target value (see the header).
double Badness(const MetricBound& target, double v, int corners) {
  const bool lower_better = quality::MetricDirection(target.metric) ==
                            quality::Direction::kLowerIsBetter;
  double ideal = 0.0;
  switch (target.metric) {
    case Metric::kTaper:
    case Metric::kWarp: ideal = 0.0; break;
    case Metric::kAspectRatio:
    case Metric::kDistortion:
    case Metric::kScaledJacobian: ideal = 1.0; break;
    case Metric::kSkew: ideal = 90.0; break;
    case Metric::kMinAngle:
    case Metric::kMaxAngle: ideal = corners == 4 ? 90.0 : 60.0; break;
    case Metric::kMinEdgeLength:
      return std::abs(target.value) / std::max(v, 1e-300);
  }
  return lower_better ? v - ideal : ideal - v;
}

// A constraint bound in force for an element with `corners` corners.
MetricBound BoundFor(const MetricBound& c, int corners, const quality::Thresholds& th) {
  MetricBound b = c;
  if (corners == 3 && ((c.metric == Metric::kMinAngle && !th.min_angle_overridden) ||
                       (c.metric == Metric::kMaxAngle && !th.max_angle_overridden))) {
    b.value = th.For(c.metric, 3);
  }
  return b;
}

class Smoother {
 public:
  Smoother(ShellMesh& mesh, MeshBinding& binding, const LocalSmoothOptions& options,
           const quality::Thresholds& thresholds, const LocalOptimiserSettings& settings,
           std::vector<Vec3> normals)
      : mesh_(mesh),
        binding_(binding),
        options_(options),
        thresholds_(thresholds),
        settings_(settings),
        normals_(std::move(normals)) {
    const int32_t nn = mesh.NumNodes();
    ring_start_.assign(nn + 1, 0);
    for (const auto& en : mesh.element_nodes) {
      for (int k = 0; k < Corners(en); ++k) ++ring_start_[en[k] + 1];
    }
    for (int32_t i = 0; i < nn; ++i) ring_start_[i + 1] += ring_start_[i];
    ring_.resize(ring_start_[nn]);
    std::vector<int32_t> fill(ring_start_.begin(), ring_start_.end() - 1);
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      const auto& en = mesh.element_nodes[e];
      for (int k = 0; k < Corners(en); ++k) ring_[fill[en[k]]++] = e;
    }
    prev_.assign(nn, -1);
    next_.assign(nn, -1);
    const Brep& brep = binding.geometry().brep;
    for (const CurveNodeChain& chain : mesh.curve_chains) {
      const int curve = brep.CurveIndex(chain.curve_tag);
      const int m = static_cast<int>(chain.nodes.size());
      const int period = chain.closed ? m - 1 : m;
      if (period < 2) continue;
      for (int i = 0; i < m; ++i) {
        const int32_t node = chain.nodes[i];
        const NodeLocation& loc = binding.locations()[node];
        if (loc.dim != EntityDim::kCurve || loc.entity != curve) continue;
        int ip = i - 1, in = i + 1;
        if (chain.closed) {
          ip = (i - 1 + period) % period;
          in = (i + 1) % period;
        }
        if (ip < 0 || in >= m) continue;
        prev_[node] = chain.nodes[ip];
        next_[node] = chain.nodes[in];
      }
    }
  }

  bool Fails(int32_t e, const std::array<Vec3, 4>& c) const {
    const int nc = Corners(mesh_.element_nodes[e]);
    if (!Applies(options_.target.metric, nc)) return false;
    return !options_.target.Holds(
        MetricValue(options_.target.metric, quality::Corners(c.data(), nc), normals_[e]));
  }

  std::array<Vec3, 4> CornersOf(int32_t e) const {
    std::array<Vec3, 4> c;
    const auto& en = mesh_.element_nodes[e];
    for (int k = 0; k < Corners(en); ++k) c[k] = mesh_.xyz[en[k]];
    return c;
  }

  std::vector<int32_t> FailingElements() const {
    std::vector<int32_t> out;
    for (int32_t e = 0; e < mesh_.NumElements(); ++e) {
      if (Fails(e, CornersOf(e))) out.push_back(e);
    }
    return out;
  }

  // State of one node's one-ring before a move.
  struct RingElement {
    int32_t e;
    int corner;  // index of the node in the element
    int nc;
    std::array<Vec3, 4> c;
    uint32_t held = 0;  // bit i: constraint i held before
    bool target_passed = false;
  };

  void PrepareRing(int32_t node) {
    ring_state_.clear();
    for (int32_t i = ring_start_[node]; i < ring_start_[node + 1]; ++i) {
      const int32_t e = ring_[i];
      RingElement r;
      r.e = e;
      const auto& en = mesh_.element_nodes[e];
      r.nc = Corners(en);
      r.corner = 0;
      for (int k = 0; k < r.nc; ++k) {
        r.c[k] = mesh_.xyz[en[k]];
        if (en[k] == node) r.corner = k;
      }
      const quality::Corners p(r.c.data(), r.nc);
      for (size_t ci = 0; ci < options_.constraints.size() && ci < 32; ++ci) {
        const MetricBound b = BoundFor(options_.constraints[ci], r.nc, thresholds_);
        if (Applies(b.metric, r.nc) && b.Holds(MetricValue(b.metric, p, normals_[e]))) {
          r.held |= 1u << ci;
        }
      }
      r.target_passed = !Applies(options_.target.metric, r.nc) ||
                        options_.target.Holds(
                            MetricValue(options_.target.metric, p, normals_[e]));
      ring_state_.push_back(r);
    }
  }

  // Objective of the node at x (extreme barrier for a refused candidate).
  double Evaluate(const Vec3& x) {
    ++evaluations_;
    double sum = 0.0, worst = 0.0;
    for (RingElement& r : ring_state_) {
      const Vec3 saved = r.c[r.corner];
      r.c[r.corner] = x;
      const quality::Corners p(r.c.data(), r.nc);
      const Vec3& n = normals_[r.e];
      bool refused = quality::IsInverted(p, n);
      for (size_t ci = 0; !refused && ci < options_.constraints.size() && ci < 32; ++ci) {
        if (!(r.held & (1u << ci))) continue;
        const MetricBound b = BoundFor(options_.constraints[ci], r.nc, thresholds_);
        if (!b.Holds(MetricValue(b.metric, p, n))) refused = true;
      }
      if (!refused && Applies(options_.target.metric, r.nc)) {
        const double v = MetricValue(options_.target.metric, p, n);
        if (settings_.keep_passing && r.target_passed && !options_.target.Holds(v)) refused = true;
        const double b = Badness(options_.target, v, r.nc);
        sum += b * b;
        worst = std::max(worst, b);
      }
      r.c[r.corner] = saved;
      if (refused) return kBarrier;
    }
    return worst_mode_ ? worst : sum;
  }

  double LocalSize() const {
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

  bool Accept(double f_new, double f_old) const {
    return f_new < kBarrier && f_new < f_old - 1e-9 * std::abs(f_old);
  }

  // Returns true when the node moved.
  bool OptimiseFaceNode(int32_t node) {
    NodeLocation& loc = binding_.mutable_locations()[node];
    const FaceLocator* face = binding_.geometry().index.face(loc.entity);
    if (face == nullptr) return false;
    PrepareRing(node);
    if (ring_state_.empty()) return false;
    const Vec3 p = mesh_.xyz[node];
    const double f_old = Evaluate(p);
    if (f_old >= kBarrier) return false;
    // Angle-weighted normal.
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
    Vec3 e1 = x1 - x1.dot(normal) * normal;
    if (e1.norm() <= 0.0) return false;
    e1.normalize();
    const Vec3 e2 = normal.cross(e1);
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
      return fp ? Evaluate(fp->point) : kBarrier;
    };
    Vec2 best = Vec2::Zero();
    double f_best = kBarrier;
    if (settings_.optimiser == LocalOptimiser::kPowellBrent) {
      const optimise::PowellResult r = optimise::MinimisePowell(
          objective, Vec2::Zero(),
          [&](const Vec2& q, const Vec2& d) { return polygon_.LineInterval(q, d); },
          {Vec2(h, 0.0), Vec2(0.0, h)}, settings_.powell);
      best = r.x;
      f_best = r.fx;
    } else {
      Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
      for (const RingElement& r : ring_state_) {
        for (int k = 0; k < r.nc; ++k) {
          lo = lo.cwiseMin(uv_of(r.c[k]));
          hi = hi.cwiseMax(uv_of(r.c[k]));
        }
      }
      optimise::NloptOptions no = settings_.nlopt;
      no.xtol_abs *= h;
      no.initial_step = 0.25 * h;
      const std::array<double, 2> x0{0.0, 0.0}, l{lo.x(), lo.y()}, u{hi.x(), hi.y()};
      auto res = optimise::MinimiseNlopt(
          NloptMethodOf(), [&](std::span<const double> x) { return objective(Vec2(x[0], x[1])); },
          x0, l, u, no);
      if (!res.ok()) return false;
      best = Vec2(res->x[0], res->x[1]);
      f_best = res->fx;
    }
    if (!Accept(f_best, f_old)) return false;
    const std::optional<FacePoint> fp = locate(best);
    if (!fp || Evaluate(fp->point) != f_best) return false;
    mesh_.xyz[node] = fp->point;
    loc.facet = fp->facet;
    loc.bary = fp->bary;
    loc.distance = 0.0;
    return true;
  }

  optimise::NloptMethod NloptMethodOf() const {
    switch (settings_.optimiser) {
      case LocalOptimiser::kNloptCobyla: return optimise::NloptMethod::kCobyla;
      case LocalOptimiser::kNloptPraxis: return optimise::NloptMethod::kPraxis;
      default: return optimise::NloptMethod::kBobyqa;
    }
  }

  double ArcOf(const CurveLocator& curve, int curve_index, int32_t node, int32_t hint) const {
    const NodeLocation& l = binding_.locations()[node];
    if (l.dim == EntityDim::kCurve && l.entity == curve_index) {
      return curve.ArcLength(l.segment, l.tau);
    }
    const CurvePoint cp = curve.ClosestNear(mesh_.xyz[node], hint, 1e300);
    return curve.ArcLength(cp.segment, cp.tau);
  }

  bool OptimiseEdgeNode(int32_t node) {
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
    const double length = curve->Length();
    const double s_prev = ArcOf(*curve, loc.entity, prev, loc.segment);
    const double s_next = ArcOf(*curve, loc.entity, next, loc.segment);
    const double s_node = curve->ArcLength(loc.segment, loc.tau);
    auto mod = [&](double s) { return s - length * std::floor(s / length); };
    bool forward = true;
    if (curve->closed()) forward = mod(s_node - s_prev) < mod(s_next - s_prev);
    auto between = [&](double s) {
      if (!curve->closed()) return (s - s_prev) * (s_next - s) > 0.0;
      if (forward) {
        const double d = mod(s - s_prev);
        return d > 0.0 && d < mod(s_next - s_prev);
      }
      const double d = mod(s_prev - s);
      return d > 0.0 && d < mod(s_prev - s_next);
    };
    // Parametrisation x(t), t ∈ (lo, hi).
    const Vec3 a = pp - p, b = pn - p;
    const double sin_ab = a.cross(b).norm() / std::max(a.norm() * b.norm(), 1e-300);
    bool straight = sin_ab < 1e-3;
    Vec3 centre = Vec3::Zero(), u1 = Vec3::Zero(), u2 = Vec3::Zero(), dir = Vec3::Zero();
    double radius = 0.0, t_end = 0.0, t0 = 0.0;
    if (!straight) {
      const Vec3 axb = a.cross(b);
      centre = p + (a.squaredNorm() * b - b.squaredNorm() * a).cross(axb) /
                       (2.0 * axb.squaredNorm());
      radius = (pp - centre).norm();
      const Vec3 nh = (p - pp).cross(pn - p).normalized();
      u1 = (pp - centre) / radius;
      u2 = nh.cross(u1);
      auto angle = [&](const Vec3& x) {
        double t = std::atan2((x - centre).dot(u2), (x - centre).dot(u1));
        if (t < 0.0) t += 2.0 * std::numbers::pi;
        return t;
      };
      t_end = angle(pn);
      t0 = angle(p);
      if (!(t0 > 0.0 && t0 < t_end) || !(radius > 0.0)) straight = true;
    }
    if (straight) {
      t_end = (pn - pp).norm();
      if (!(t_end > 0.0)) return false;
      dir = (pn - pp) / t_end;
      t0 = std::clamp((p - pp).dot(dir), 0.0, t_end);
    }
    auto point_at = [&](double t) -> Vec3 {
      if (straight) return pp + t * dir;
      return centre + radius * (std::cos(t) * u1 + std::sin(t) * u2);
    };
    const double scale = straight ? h : h / radius;  // t units per local size
    const double eps = 1e-3 * t_end;
    const double lo = eps, hi = t_end - eps;
    if (!(hi > lo)) return false;
    t0 = std::clamp(t0, lo, hi);
    auto locate = [&](double t) {
      return curve->ClosestNear(point_at(t), loc.segment, h);
    };
    auto objective = [&](double t) {
      const CurvePoint cp = locate(t);
      if (!between(curve->ArcLength(cp.segment, cp.tau))) return kBarrier;
      return Evaluate(cp.point);
    };
    double t_best = t0, f_best = kBarrier;
    if (settings_.optimiser == LocalOptimiser::kPowellBrent) {
      optimise::BrentOptions bo = settings_.brent;
      bo.xtol_abs *= scale;
      const double f0 = objective(t0);
      const optimise::BrentResult r = optimise::MinimiseBrent(objective, lo, hi, bo, t0, f0);
      t_best = r.x;
      f_best = r.fx;
    } else {
      optimise::NloptOptions no = settings_.nlopt;
      no.xtol_abs *= scale;
      no.initial_step = 0.25 * scale;
      const std::array<double, 1> x0{t0}, l{lo}, u{hi};
      auto res = optimise::MinimiseNlopt(
          NloptMethodOf(), [&](std::span<const double> x) { return objective(x[0]); }, x0, l, u,
          no);
      if (!res.ok()) return false;
      t_best = res->x[0];
      f_best = res->fx;
    }
    if (!Accept(f_best, f_old)) return false;
    const CurvePoint cp = locate(t_best);
    if (!between(curve->ArcLength(cp.segment, cp.tau)) || Evaluate(cp.point) != f_best) {
      return false;
    }
    mesh_.xyz[node] = cp.point;
    loc.segment = cp.segment;
    loc.tau = cp.tau;
    loc.distance = 0.0;
    return true;
  }

  void set_worst_mode(bool w) { worst_mode_ = w; }
  long long evaluations() const { return evaluations_; }

 private:
  ShellMesh& mesh_;
  MeshBinding& binding_;
  const LocalSmoothOptions& options_;
  const quality::Thresholds& thresholds_;
  const LocalOptimiserSettings& settings_;
  std::vector<Vec3> normals_;
  std::vector<int32_t> ring_start_, ring_;
  std::vector<int32_t> prev_, next_;
  std::vector<RingElement> ring_state_;
  optimise::SearchPolygon polygon_;
  bool worst_mode_ = false;
  long long evaluations_ = 0;
};

}  // namespace

int CountFailing(const ShellMesh& mesh, const MetricBound& target,
                 const std::vector<Vec3>& reference_normals) {
  int failing = 0;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const auto& en = mesh.element_nodes[e];
    const int nc = Corners(en);
    if (!Applies(target.metric, nc)) continue;
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[en[k]];
    const Vec3 n = e < static_cast<int32_t>(reference_normals.size())
                       ? reference_normals[e]
                       : quality::DefaultReferenceNormal(quality::Corners(c.data(), nc));
    if (!target.Holds(MetricValue(target.metric, quality::Corners(c.data(), nc), n))) {
      ++failing;
    }
  }
  return failing;
}

absl::StatusOr<LocalSmoothStats> RunLocalSmoothing(ShellMesh& mesh, MeshBinding& binding,
                                                   const LocalSmoothOptions& options,
                                                   const quality::Thresholds& thresholds,
                                                   const ProgressSink& progress,
                                                   const CancellationToken* cancel) {
  return RunLocalSmoothing(mesh, binding, options, thresholds, progress, cancel,
                           LocalOptimiserSettings{});
}

absl::StatusOr<LocalSmoothStats> RunLocalSmoothing(ShellMesh& mesh, MeshBinding& binding,
                                                   const LocalSmoothOptions& options,
                                                   const quality::Thresholds& thresholds,
                                                   const ProgressSink& progress,
                                                   const CancellationToken* cancel,
                                                   const LocalOptimiserSettings& settings) {
  const Clock::time_point start = Clock::now();
  if (binding.locations().size() != mesh.xyz.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "RunLocalSmoothing: the binding has ", binding.locations().size(),
        " node locations but the mesh has ", mesh.xyz.size(), " nodes"));
  }
  if (options.constraints.size() > 32) {
    return absl::InvalidArgumentError(absl::StrCat(
        "RunLocalSmoothing: at most 32 constraints are supported, got ",
        options.constraints.size()));
  }
  ASSIGN_OR_RETURN(std::vector<Vec3> normals,
                   quality::ComputeReferenceNormals(mesh, binding.geometry().brep));
  Smoother smoother(mesh, binding, options, thresholds, settings, std::move(normals));
  LocalSmoothStats stats;
  auto emit = [&](int iteration, int failing) {
    ProgressEvent ev;
    ev.stage = "local";
    ev.iteration = iteration;
    ev.failing = failing;
    ev.elapsed_s = Seconds(start, Clock::now());
    stats.iterations.push_back(ev);
    if (progress) progress(ev);
  };
  std::vector<int32_t> failing = smoother.FailingElements();
  stats.failing_before = static_cast<int>(failing.size());
  emit(0, stats.failing_before);
  stats.stop_reason = "max_iterations";
  bool worst_next = false;
  std::vector<int32_t> face_nodes, edge_nodes;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (failing.empty()) {
      stats.stop_reason = "no_failures";
      break;
    }
    if (IsCancelled(cancel)) return absl::CancelledError("local smoothing cancelled");
    const bool worst_mode = worst_next || it == options.max_iterations - 1;
    smoother.set_worst_mode(worst_mode);
    face_nodes.clear();
    edge_nodes.clear();
    for (int32_t e : failing) {
      const auto& en = mesh.element_nodes[e];
      for (int k = 0; k < Corners(en); ++k) {
        const EntityDim dim = binding.locations()[en[k]].dim;
        if (dim == EntityDim::kFace) face_nodes.push_back(en[k]);
        if (dim == EntityDim::kCurve) edge_nodes.push_back(en[k]);
      }
    }
    for (auto* v : {&face_nodes, &edge_nodes}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    int moved = 0;
    Clock::time_point t0 = Clock::now();
    for (size_t i = 0; i < face_nodes.size(); ++i) {
      if ((i & 63) == 63 && IsCancelled(cancel)) {
        return absl::CancelledError("local smoothing cancelled");
      }
      ++stats.face_optimisations;
      if (smoother.OptimiseFaceNode(face_nodes[i])) {
        ++moved;
        ++stats.face_moves;
      }
    }
    Clock::time_point t1 = Clock::now();
    stats.t_face_optimisation += Seconds(t0, t1);
    for (size_t i = 0; i < edge_nodes.size(); ++i) {
      if ((i & 63) == 63 && IsCancelled(cancel)) {
        return absl::CancelledError("local smoothing cancelled");
      }
      ++stats.edge_optimisations;
      if (smoother.OptimiseEdgeNode(edge_nodes[i])) {
        ++moved;
        ++stats.edge_moves;
      }
    }
    stats.t_edge_optimisation += Seconds(t1, Clock::now());
    const size_t failing_previous = failing.size();
    failing = smoother.FailingElements();
    emit(it + 1, static_cast<int>(failing.size()));
    if (moved == 0 && worst_mode) {
      stats.stop_reason = failing.empty() ? "no_failures" : "no_progress";
      break;
    }
    // The sum objective has stalled: switch to the worst-value objective (eq. 17) for the
    // remaining iterations (measured: it fixes elements the sum no longer reaches).
    if (failing.size() >= failing_previous) worst_next = true;
  }
  if (failing.empty()) stats.stop_reason = "no_failures";
  stats.failing_after = static_cast<int>(failing.size());
  stats.evaluations = smoother.evaluations();
  stats.t_total = Seconds(start, Clock::now());
  return stats;
}

}  // namespace shellsmooth
