#include "core/optimise/local_smoother.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/optimise/search_polygon.h"
#include "core/quality/metrics.h"
#include "core/quality/reference_normals.h"
#include "core/spatial/node_location.h"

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
// Count objective: weight of one failing one-ring element, and of Σ b² (tie-breaker).
constexpr double kCountWeight = 1e4;
constexpr double kCountSumWeight = 1e-3;
// Repair moves: cost of one refused element in the soft objective (above any count term).
constexpr double kRepairPenalty = 1e6;
// The element a repair move makes pass weighs this many refused elements.
constexpr double kMustPassWeight = 100.0;

enum class Objective { kSum, kWorst, kCount };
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
    moving_.assign(nn, 0);
    if (options.min_edge_ratio > 0.0) {
      edge_floor_.resize(mesh.NumElements());
      for (int32_t e = 0; e < mesh.NumElements(); ++e) {
        const std::array<Vec3, 4> c = CornersOf(e);
        const double now = ShortestEdge(quality::Corners(c.data(), Corners(mesh.element_nodes[e])));
        const double reference =
            options.reference_min_edge.empty() ? now : options.reference_min_edge[e];
        // An element already below the floor may not get shorter than it is.
        edge_floor_[e] = std::min(options.min_edge_ratio * reference, now);
      }
    }
    prev_.assign(nn, -1);
    next_.assign(nn, -1);
    node_version_.assign(nn, 0);
    joint_refused_at_.assign(mesh.NumElements(), 0);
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

  // The nodes the candidates evaluated next move (PrepareRing / PrepareUnion): they are put
  // on their entity, at distance 0.
  void SetMoving(std::span<const int32_t> nodes) {
    for (int32_t m : moving_list_) moving_[m] = 0;
    moving_list_.assign(nodes.begin(), nodes.end());
    for (int32_t m : moving_list_) moving_[m] = 1;
  }
  // The two rules on element e's shortest edge (corners p), from one computation of it:
  // * the floor: at least edge_floor_[e] (LocalSmoothOptions::min_edge_ratio);
  // * the mesh binds again: every corner not being moved lies within MeshBinding's default
  //   location tolerance (LocateOptions::relative_tolerance × the shortest edge) of its entity.
  //   The global stage's Hermite lift leaves curve nodes up to half that off their polylines; a
  //   move that shortened an element edge next to such a node could make the output fail a
  //   fresh Bind (docs/benchmarks.md "Local stage", the re-binding rule).
  bool KeepsEdges(int32_t e, const quality::Corners& p) const {
    const double shortest = ShortestEdge(p);
    if (!edge_floor_.empty() && shortest < edge_floor_[e]) return false;
    const double tolerance = LocateOptions{}.relative_tolerance * shortest;
    const auto& en = mesh_.element_nodes[e];
    for (size_t k = 0; k < p.size(); ++k) {
      if (!moving_[en[k]] && binding_.locations()[en[k]].distance > tolerance) return false;
    }
    return true;
  }
  // quality::MinEdgeLength without its full element analysis (this is on the hot path).
  static double ShortestEdge(const quality::Corners& p) {
    const int nc = static_cast<int>(p.size());
    double shortest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < nc; ++k) shortest = std::min(shortest, (p[(k + 1) % nc] - p[k]).norm());
    return shortest;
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
    int bounds_begin = 0, bounds_end = 0;  // its bounds in force: ring_bounds_[begin, end)
    bool target_passed = false;
  };

  // Appends the constraint bounds in force on element e (corners p) for a move from here: each
  // constraint that holds now, and (LocalSmoothOptions::constraints_never_worse) each that fails
  // now as "no worse than now" (up to a relative 1e-9).
  void AppendBoundsInForce(int32_t e, const quality::Corners& p, std::vector<MetricBound>& out) {
    const int nc = static_cast<int>(p.size());
    for (size_t ci = 0; ci < options_.constraints.size(); ++ci) {
      MetricBound b = ConstraintBoundFor(options_.constraints[ci], nc, thresholds_);
      if (!Applies(b.metric, nc)) continue;
      const double v = MetricValue(b.metric, p, normals_[e]);
      if (!b.Holds(v)) {
        if (!options_.constraints_never_worse) continue;
        const double tol = 1e-9 * std::max(1.0, std::abs(v));
        b.value = b.comparison == MetricBound::Comparison::kLess ? v + tol : v - tol;
      }
      out.push_back(b);
    }
  }
  // Whether corners p (reference normal n) meet every bound of [first, last).
  static bool MeetsBounds(const MetricBound* first, const MetricBound* last,
                          const quality::Corners& p, const Vec3& n) {
    for (; first != last; ++first) {
      if (!first->Holds(MetricValue(first->metric, p, n))) return false;
    }
    return true;
  }

  void PrepareRing(int32_t node) {
    const int32_t moving[] = {node};
    SetMoving(moving);
    ring_state_.clear();
    ring_bounds_.clear();
    ring_failing_ = 0;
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
      r.bounds_begin = static_cast<int>(ring_bounds_.size());
      AppendBoundsInForce(e, p, ring_bounds_);
      r.bounds_end = static_cast<int>(ring_bounds_.size());
      r.target_passed = !Applies(options_.target.metric, r.nc) ||
                        options_.target.Holds(
                            MetricValue(options_.target.metric, p, normals_[e]));
      ring_failing_ += !r.target_passed;
      ring_state_.push_back(r);
    }
  }

  // Objective of the node at x (extreme barrier for a refused candidate).
  double Evaluate(const Vec3& x) {
    ++evaluations_;
    double sum = 0.0, worst = 0.0, excess = 0.0;
    int failing = 0;
    for (RingElement& r : ring_state_) {
      const Vec3 saved = r.c[r.corner];
      r.c[r.corner] = x;
      const quality::Corners p(r.c.data(), r.nc);
      const Vec3& n = normals_[r.e];
      bool refused = quality::IsInverted(p, n) || !KeepsEdges(r.e, p) ||
                     !MeetsBounds(ring_bounds_.data() + r.bounds_begin,
                                  ring_bounds_.data() + r.bounds_end, p, n);
      if (!refused && Applies(options_.target.metric, r.nc)) {
        const double v = MetricValue(options_.target.metric, p, n);
        const bool holds = options_.target.Holds(v);
        if (objective_ != Objective::kCount && settings_.keep_passing && r.target_passed &&
            !holds) {
          refused = true;
        }
        const double b = Badness(options_.target, v, r.nc);
        sum += b * b;
        worst = std::max(worst, b);
        if (!holds) {
          ++failing;
          excess += std::max(0.0, b - Badness(options_.target, options_.target.value, r.nc));
        }
      }
      r.c[r.corner] = saved;
      if (refused) return kBarrier;
    }
    switch (objective_) {
      case Objective::kSum: return sum;
      case Objective::kWorst: return worst;
      case Objective::kCount:
        if (failing > ring_failing_) return kBarrier;
        return kCountWeight * failing + std::min(excess, 0.5 * kCountWeight) +
               kCountSumWeight * std::min(sum, 0.5 * kCountWeight / kCountSumWeight);
    }
    return sum;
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
    Touch(node);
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
    Touch(node);
    loc.segment = cp.segment;
    loc.tau = cp.tau;
    loc.distance = 0.0;
    return true;
  }

  // ---- Joint moves (count objective): several free nodes optimised together. ----

  // Search space of one node in a joint move: a face node moves in its tangent plane (uv, the
  // projected one-ring as feasible region, then put back on its face); a curve node moves by
  // arc length t along its curve polyline, strictly between its chain neighbours.
  struct NodeSpace {
    int32_t node = -1;
    bool on_face = false;
    const FaceLocator* face = nullptr;
    const CurveLocator* curve = nullptr;
    Vec3 p = Vec3::Zero(), e1 = Vec3::Zero(), e2 = Vec3::Zero();
    optimise::SearchPolygon polygon;
    double s0 = 0.0, sign = 1.0;  // curve: arc length of the node, direction prev → next
    double gap_next = 0.0;        // curve: arc length from the node to its next chain node
    std::array<double, 2> lo{0.0, 0.0}, hi{0.0, 0.0};
    double h = 0.0;  // local size
  };

  // Builds the search space of `node`; false for a node that cannot move (vertex, chain end,
  // degenerate one-ring).
  bool BuildSpace(int32_t node, NodeSpace& sp) {
    const NodeLocation& loc = binding_.locations()[node];
    sp.node = node;
    sp.on_face = false;  // `sp` is reused: reset what the two kinds set differently
    sp.face = nullptr;
    sp.curve = nullptr;
    sp.lo = {0.0, 0.0};
    sp.hi = {0.0, 0.0};
    PrepareRing(node);
    if (ring_state_.empty()) return false;
    sp.h = LocalSize();
    if (!(sp.h > 0.0)) return false;
    const Vec3 p = mesh_.xyz[node];
    sp.p = p;
    if (loc.dim == EntityDim::kFace) {
      sp.on_face = true;
      sp.face = binding_.geometry().index.face(loc.entity);
      if (sp.face == nullptr) return false;
      Vec3 normal = Vec3::Zero();
      for (const RingElement& r : ring_state_) {
        const Vec3 a = r.c[(r.corner + 1) % r.nc] - p;
        const Vec3 b = r.c[(r.corner + r.nc - 1) % r.nc] - p;
        Vec3 cn = a.cross(b);
        const double len = cn.norm();
        if (len <= 0.0) continue;
        cn /= len;
        if (cn.dot(normals_[r.e]) < 0.0) cn = -cn;
        normal += std::atan2(len, a.dot(b)) * cn;
      }
      if (normal.norm() <= 0.0) return false;
      normal.normalize();
      const Vec3 x1 = ring_state_[0].c[(ring_state_[0].corner + 1) % ring_state_[0].nc] - p;
      sp.e1 = x1 - x1.dot(normal) * normal;
      if (sp.e1.norm() <= 0.0) return false;
      sp.e1.normalize();
      sp.e2 = normal.cross(sp.e1);
      sp.polygon.Clear();
      sp.polygon.SetCentre(p);
      Vec2 lo(0.0, 0.0), hi(0.0, 0.0);
      for (const RingElement& r : ring_state_) {
        for (int j = 1; j + 1 < r.nc; ++j) {
          const Vec3& a = r.c[(r.corner + j) % r.nc];
          const Vec3& b = r.c[(r.corner + j + 1) % r.nc];
          const Vec2 ua((a - p).dot(sp.e1), (a - p).dot(sp.e2));
          const Vec2 ub((b - p).dot(sp.e1), (b - p).dot(sp.e2));
          sp.polygon.AddTriangle(ua, a, ub, b);
          lo = lo.cwiseMin(ua).cwiseMin(ub);
          hi = hi.cwiseMax(ua).cwiseMax(ub);
        }
      }
      sp.lo = {lo.x(), lo.y()};
      sp.hi = {hi.x(), hi.y()};
      return true;
    }
    if (loc.dim != EntityDim::kCurve) return false;
    const int32_t prev = prev_[node], next = next_[node];
    if (prev < 0 || next < 0) return false;
    sp.curve = binding_.geometry().index.curve(loc.entity);
    if (sp.curve == nullptr) return false;
    const double length = sp.curve->Length();
    const double s_prev = ArcOf(*sp.curve, loc.entity, prev, loc.segment);
    const double s_next = ArcOf(*sp.curve, loc.entity, next, loc.segment);
    sp.s0 = sp.curve->ArcLength(loc.segment, loc.tau);
    double d_prev = 0.0, d_next = 0.0;
    if (sp.curve->closed()) {
      auto mod = [&](double x) { return x - length * std::floor(x / length); };
      const bool forward = mod(sp.s0 - s_prev) < mod(s_next - s_prev);
      sp.sign = forward ? 1.0 : -1.0;
      d_prev = forward ? mod(sp.s0 - s_prev) : mod(s_prev - sp.s0);
      d_next = forward ? mod(s_next - sp.s0) : mod(sp.s0 - s_next);
    } else {
      if ((sp.s0 - s_prev) * (s_next - sp.s0) <= 0.0) return false;
      sp.sign = s_next > s_prev ? 1.0 : -1.0;
      d_prev = std::abs(sp.s0 - s_prev);
      d_next = std::abs(s_next - sp.s0);
    }
    sp.gap_next = d_next;
    sp.lo = {-0.98 * d_prev, 0.0};
    sp.hi = {0.98 * d_next, 0.0};
    return sp.hi[0] > sp.lo[0];
  }

  int Dims(const NodeSpace& sp) const { return sp.on_face ? 2 : 1; }

  // Position of a node at parameters x (1 or 2 values); nullopt outside the search space.
  struct Placed {
    Vec3 point;
    FacePoint fp;
    CurvePoint cp;
  };
  std::optional<Placed> Place(const NodeSpace& sp, const double* x) const {
    Placed out;
    if (sp.on_face) {
      const std::optional<Vec3> q = sp.polygon.Map(Vec2(x[0], x[1]));
      if (!q) return std::nullopt;
      out.fp = sp.face->Closest(*q, binding_.locations()[sp.node].facet);
      out.point = out.fp.point;
      return out;
    }
    if (!(x[0] > sp.lo[0] && x[0] < sp.hi[0])) return std::nullopt;
    out.cp = sp.curve->AtArcLength(sp.s0 + sp.sign * x[0]);
    out.point = out.cp.point;
    return out;
  }

  // The union of the one-rings of `nodes`, with what held before (as PrepareRing).
  void PrepareUnion(const std::vector<int32_t>& nodes) {
    SetMoving(nodes);
    union_.clear();
    for (int32_t node : nodes) {
      for (int32_t i = ring_start_[node]; i < ring_start_[node + 1]; ++i) union_.push_back(ring_[i]);
    }
    std::sort(union_.begin(), union_.end());
    union_.erase(std::unique(union_.begin(), union_.end()), union_.end());
    union_bounds_.clear();
    union_bounds_start_.assign(1, 0);
    union_failed_.assign(union_.size(), 0);
    union_failing_ = 0;
    for (size_t i = 0; i < union_.size(); ++i) {
      const int32_t e = union_[i];
      const std::array<Vec3, 4> c = CornersOf(e);
      const int nc = Corners(mesh_.element_nodes[e]);
      const quality::Corners p(c.data(), nc);
      AppendBoundsInForce(e, p, union_bounds_);
      union_bounds_start_.push_back(static_cast<int>(union_bounds_.size()));
      union_failed_[i] = Fails(e, c);
      union_failing_ += union_failed_[i];
    }
  }

  // Count objective over the union ring with mesh_.xyz as it is (candidate positions written).
  double EvaluateUnion() {
    ++evaluations_;
    double sum = 0.0, excess = 0.0;
    int failing = 0;
    for (size_t i = 0; i < union_.size(); ++i) {
      const int32_t e = union_[i];
      const std::array<Vec3, 4> c = CornersOf(e);
      const int nc = Corners(mesh_.element_nodes[e]);
      const quality::Corners p(c.data(), nc);
      const Vec3& n = normals_[e];
      if (!KeepsHeld(i, p, n)) return kBarrier;
      if (!Applies(options_.target.metric, nc)) continue;
      const double v = MetricValue(options_.target.metric, p, n);
      const double b = Badness(options_.target, v, nc);
      sum += b * b;
      if (!options_.target.Holds(v)) {
        ++failing;
        excess += std::max(0.0, b - Badness(options_.target, options_.target.value, nc));
      }
    }
    if (failing > union_failing_) return kBarrier;
    return kCountWeight * failing + std::min(excess, 0.5 * kCountWeight) +
           kCountSumWeight * std::min(sum, 0.5 * kCountWeight / kCountSumWeight);
  }

  // Soft form of EvaluateUnion for the repair moves: refusals become penalties, so the search
  // can travel from an infeasible start (a failing element made to pass, its neighbours
  // violating) to a feasible point. Each refused element (inverted, a constraint that held
  // now fails, `must_pass` failing the target) costs kRepairPenalty plus kRepairPenalty × its
  // relative violation; the rest is EvaluateUnion's count objective without its barrier.
  struct SoftTerms {
    double refused = 0.0, violation = 0.0, excess = 0.0, sum = 0.0;
    int failing = 0;
    void Add(const SoftTerms& o, double sign) {
      refused += sign * o.refused;
      violation += sign * o.violation;
      excess += sign * o.excess;
      sum += sign * o.sum;
      failing += sign > 0 ? o.failing : -o.failing;
    }
  };
  // Terms of union element i (mesh_.xyz as it is).
  SoftTerms SoftTermsOf(size_t i, int32_t must_pass) const {
    SoftTerms t;
    const int32_t e = union_[i];
    const std::array<Vec3, 4> c = CornersOf(e);
    const int nc = Corners(mesh_.element_nodes[e]);
    const quality::Corners p(c.data(), nc);
    const Vec3& n = normals_[e];
    bool bad = quality::IsInverted(p, n) || !KeepsEdges(e, p);
    for (int k = union_bounds_start_[i]; k < union_bounds_start_[i + 1]; ++k) {
      const MetricBound& b = union_bounds_[k];
      const double v = MetricValue(b.metric, p, n);
      if (!b.Holds(v)) {
        bad = true;
        t.violation += std::abs(v - b.value) / std::max(std::abs(b.value), 1e-12);
      }
    }
    if (Applies(options_.target.metric, nc)) {
      const double v = MetricValue(options_.target.metric, p, n);
      const double b = Badness(options_.target, v, nc);
      t.sum = b * b;
      if (!options_.target.Holds(v)) {
        t.failing = 1;
        const double b_thr = Badness(options_.target, options_.target.value, nc);
        t.excess = std::max(0.0, b - b_thr);
        if (e == must_pass) {
          t.refused += kMustPassWeight;
          t.violation += kMustPassWeight *
                         (std::max(0.0, b - b_thr) / std::max(std::abs(b_thr), 1e-12) + 1e-3);
        }
      }
    }
    t.refused += bad;
    return t;
  }
  static double SoftValue(const SoftTerms& t) {
    return kRepairPenalty * (t.refused + std::min(std::max(t.violation, 0.0), 1e6)) +
           kCountWeight * t.failing + std::min(std::max(t.excess, 0.0), 0.5 * kCountWeight) +
           kCountSumWeight * std::min(std::max(t.sum, 0.0), 0.5 * kCountWeight / kCountSumWeight);
  }
  double EvaluateUnionSoft(int32_t must_pass) {
    ++evaluations_;
    SoftTerms t;
    for (size_t i = 0; i < union_.size(); ++i) t.Add(SoftTermsOf(i, must_pass), 1.0);
    return SoftValue(t);
  }

  // Joint move of the free nodes `nodes` (count objective over the union of their one-rings,
  // settings_.joint_method in the concatenated search-space parameters). `start` (empty: the
  // current positions) is the starting point; with must_pass ≥ 0 the search minimises
  // EvaluateUnionSoft(must_pass) instead, and the end point is accepted only under the hard
  // rules (EvaluateUnion below its value before the move). `max_evaluations` ≤ 0: the
  // settings' budget. Returns true when the nodes moved.
  bool JointMove(const std::vector<int32_t>& nodes, std::span<const double> start,
                 int32_t must_pass, int max_evaluations, std::vector<double>* end = nullptr) {
    if (end != nullptr) end->clear();
    const int dims = BuildSpaces(nodes);
    if (dims < 0) return false;
    if (!start.empty() && static_cast<int>(start.size()) != dims) return false;
    PrepareUnion(nodes);
    if (union_failing_ == 0) return false;
    std::vector<Vec3> saved(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) saved[i] = mesh_.xyz[nodes[i]];
    const double f_old = EvaluateUnion();
    if (f_old >= kBarrier) return false;
    std::vector<double> x0(dims, 0.0), lo(dims), hi(dims);
    if (!start.empty()) x0.assign(start.begin(), start.end());
    double h = 0.0;
    for (size_t i = 0, k = 0; i < nodes.size(); ++i) {
      for (int d = 0; d < Dims(spaces_[i]); ++d, ++k) {
        lo[k] = spaces_[i].lo[d];
        hi[k] = spaces_[i].hi[d];
        if (!(x0[k] >= lo[k] && x0[k] <= hi[k])) return false;
      }
      h = std::max(h, spaces_[i].h);
    }
    std::vector<Placed> placed(nodes.size());
    auto set = [&](const double* x) { return SetJoint(nodes, x, placed); };
    auto restore = [&] {
      for (size_t i = 0; i < nodes.size(); ++i) mesh_.xyz[nodes[i]] = saved[i];
    };
    auto objective = [&](std::span<const double> x) {
      double f = kBarrier;
      if (set(x.data())) f = must_pass >= 0 ? EvaluateUnionSoft(must_pass) : EvaluateUnion();
      restore();
      return f;
    };
    optimise::NloptOptions no = settings_.joint;
    no.xtol_abs *= h;
    no.initial_step = 0.25 * h;
    if (max_evaluations > 0) no.max_evaluations = max_evaluations;
    if (must_pass >= 0 && set(x0.data())) {
      // Block sweeps: one node at a time (COBYLA in its 1 or 2 parameters), the others held;
      // only the elements of the moved node's one-ring are re-evaluated.
      optimise::NloptOptions nb = no;
      nb.max_evaluations = std::max(1, settings_.repair_block_evaluations);
      std::vector<SoftTerms> terms(union_.size());
      SoftTerms total;
      auto refresh = [&] {
        total = SoftTerms{};
        for (size_t i = 0; i < union_.size(); ++i) {
          terms[i] = SoftTermsOf(i, must_pass);
          total.Add(terms[i], 1.0);
        }
      };
      refresh();
      std::vector<std::vector<size_t>> touched(nodes.size());  // union indices per node
      for (size_t j = 0; j < nodes.size(); ++j) {
        for (int32_t r = ring_start_[nodes[j]]; r < ring_start_[nodes[j] + 1]; ++r) {
          touched[j].push_back(std::lower_bound(union_.begin(), union_.end(), ring_[r]) -
                               union_.begin());
        }
      }
      double fx = SoftValue(total);
      std::vector<double> xb;
      for (int sweep = 0; sweep < settings_.repair_sweeps; ++sweep) {
        const double f_sweep = fx;
        for (size_t j = 0, k = 0; j < nodes.size(); k += Dims(spaces_[j]), ++j) {
          const int d = Dims(spaces_[j]);
          xb.assign(x0.begin() + k, x0.begin() + k + d);
          const Vec3 kept = mesh_.xyz[nodes[j]];
          auto block = [&](std::span<const double> y) {
            ++evaluations_;
            std::copy(y.begin(), y.end(), x0.begin() + k);
            std::optional<Placed> pl = Place(spaces_[j], x0.data() + k);
            if (!pl || !ChainOrderHolds(nodes, x0.data())) return kBarrier;
            mesh_.xyz[nodes[j]] = pl->point;
            SoftTerms t = total;
            for (size_t i : touched[j]) {
              t.Add(terms[i], -1.0);
              t.Add(SoftTermsOf(i, must_pass), 1.0);
            }
            mesh_.xyz[nodes[j]] = kept;
            return SoftValue(t);
          };
          auto rb = optimise::MinimiseNlopt(optimise::NloptMethod::kCobyla, block, xb,
                                            std::span<const double>(lo).subspan(k, d),
                                            std::span<const double>(hi).subspan(k, d), nb);
          if (rb.ok() && rb->fx < fx) {
            std::copy(rb->x.begin(), rb->x.end(), x0.begin() + k);
            mesh_.xyz[nodes[j]] = Place(spaces_[j], x0.data() + k)->point;
            refresh();
            fx = SoftValue(total);
          } else {
            std::copy(xb.begin(), xb.end(), x0.begin() + k);
          }
        }
        if (!(fx < f_sweep)) break;
      }
    }
    restore();
    auto res = optimise::MinimiseNlopt(settings_.joint_method, objective, x0, lo, hi, no);
    if (!res.ok()) return false;
    if (!set(res->x.data())) {
      restore();
      return false;
    }
    const double f_new = EvaluateUnion();
    if (!Accept(f_new, f_old) || (must_pass < 0 && f_new != res->fx)) {
      restore();
      if (end != nullptr) *end = res->x;
      return false;
    }
    Commit(nodes, placed);
    return true;
  }

  // Builds spaces_ for `nodes`; returns the number of parameters, -1 when a node cannot move.
  // Two chain neighbours a → b (next_[a] == b) of the set on one curve share the interval
  // between them: a may go up to where b can go, b down to where a can go (SetJoint keeps
  // their order), so a pair can slide along the curve further than either alone.
  int BuildSpaces(const std::vector<int32_t>& nodes) {
    spaces_.resize(nodes.size());
    int dims = 0;
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (!BuildSpace(nodes[i], spaces_[i])) return -1;
      dims += Dims(spaces_[i]);
    }
    if (!settings_.joint_chain_intervals) return dims;
    // Chains a0 → a1 → … inside the set: widen hi forward and lo backward, in chain order.
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t i = 0; i < nodes.size(); ++i) {
        NodeSpace& a = spaces_[i];
        if (a.on_face) continue;
        for (size_t j = 0; j < nodes.size(); ++j) {
          NodeSpace& b = spaces_[j];
          if (j == i || b.on_face || b.curve != a.curve || next_[nodes[i]] != nodes[j] ||
              a.sign != b.sign) {
            continue;
          }
          a.hi[0] = std::max(a.hi[0], a.gap_next + 0.98 * b.hi[0]);
          b.lo[0] = std::min(b.lo[0], -a.gap_next + 0.98 * a.lo[0]);
        }
      }
    }
    return dims;
  }

  bool OptimiseJoint(const std::vector<int32_t>& nodes) { return JointMove(nodes, {}, -1, 0); }

  // Writes the positions of `nodes` at parameters x (spaces_ built for them) into mesh_.xyz;
  // false when a node leaves its search space or two chain neighbours of the set would swap.
  bool SetJoint(const std::vector<int32_t>& nodes, const double* x, std::vector<Placed>& placed) {
    std::vector<int>& offset = offsets_;
    offset.resize(nodes.size());
    for (size_t i = 0, k = 0; i < nodes.size(); k += Dims(spaces_[i]), ++i) offset[i] = k;
    for (size_t i = 0; i < nodes.size(); ++i) {
      std::optional<Placed> pl = Place(spaces_[i], x + offset[i]);
      if (!pl) return false;
      placed[i] = *pl;
      mesh_.xyz[nodes[i]] = pl->point;
    }
    return ChainOrderHolds(nodes, x);
  }

  // Two chain neighbours of the set (spaces_ built for `nodes`) keep their order at x.
  bool ChainOrderHolds(const std::vector<int32_t>& nodes, const double* x) const {
    for (size_t i = 0, ki = 0; i < nodes.size(); ki += Dims(spaces_[i]), ++i) {
      if (spaces_[i].on_face) continue;
      for (size_t j = 0, kj = 0; j < nodes.size(); kj += Dims(spaces_[j]), ++j) {
        if (j == i || spaces_[j].on_face || next_[nodes[i]] != nodes[j]) continue;
        if (!(spaces_[i].gap_next + x[kj] - x[ki] > 0.0)) return false;
      }
    }
    return true;
  }

  // Stores the node locations of an accepted joint move (mesh_.xyz already set).
  void Commit(const std::vector<int32_t>& nodes, const std::vector<Placed>& placed) {
    for (size_t i = 0; i < nodes.size(); ++i) {
      Touch(nodes[i]);
      NodeLocation& loc = binding_.mutable_locations()[nodes[i]];
      if (spaces_[i].on_face) {
        loc.facet = placed[i].fp.facet;
        loc.bary = placed[i].fp.bary;
      } else {
        loc.segment = placed[i].cp.segment;
        loc.tau = placed[i].cp.tau;
      }
      loc.distance = 0.0;
    }
  }

  bool Free(int32_t node) const {
    const EntityDim d = binding_.locations()[node].dim;
    return d == EntityDim::kFace || (d == EntityDim::kCurve && prev_[node] >= 0);
  }

  // Joint moves for failing element e: every pair (n, m) of a free node n of e with another
  // free node m of e or of an element of n's one-ring. Returns the number of accepted moves.
  //
  // The moves are deterministic functions of the positions of the nodes of the elements
  // touching the nodes of e's one-ring elements (and of those nodes' chain neighbours): when
  // all moves around e were refused and none of those nodes has moved since, they are skipped.
  int OptimiseJointAround(int32_t e, int& optimisations) {
    if (settings_.skip_unchanged && joint_refused_at_[e] > 0 &&
        RegionVersion(e) <= joint_refused_at_[e]) {
      return 0;
    }
    const int moves = RunJointAround(e, optimisations);
    if (moves == 0) joint_refused_at_[e] = version_clock_;
    return moves;
  }

  void Touch(int32_t node) { node_version_[node] = ++version_clock_; }

  // The settings the joint and repair moves read have changed: earlier refusals no longer
  // predict them (skip_unchanged stays exact).
  void ForgetRefusals() { std::fill(joint_refused_at_.begin(), joint_refused_at_.end(), 0); }

  // Largest node version over the dependency region of the joint moves around e: with N1 the
  // nodes of the elements touching e's nodes and N(k+1) those of the elements touching Nk, the
  // moved nodes lie in N1 (pair and repair moves) and, after l blocker levels, in N(l+1); their
  // search spaces and objectives read N(l+2) and the chain neighbours of N(l+1).
  uint64_t RegionVersion(int32_t e) {
    const int depth = 2 + (settings_.repair_moves ? std::max(0, settings_.repair_levels) : 0);
    const auto& en = mesh_.element_nodes[e];
    region_.assign(en.begin(), en.begin() + Corners(en));
    std::vector<int32_t>& inner = region_inner_;
    for (int d = 0; d < depth; ++d) {
      inner = region_;
      for (int32_t n : inner) {
        for (int32_t i = ring_start_[n]; i < ring_start_[n + 1]; ++i) {
          const auto& fn = mesh_.element_nodes[ring_[i]];
          for (int j = 0; j < Corners(fn); ++j) region_.push_back(fn[j]);
        }
      }
      std::sort(region_.begin(), region_.end());
      region_.erase(std::unique(region_.begin(), region_.end()), region_.end());
    }
    uint64_t v = 0;
    for (int32_t n : region_) v = std::max(v, node_version_[n]);
    for (int32_t n : inner) {  // N(depth − 1)
      for (int32_t m : {prev_[n], next_[n]}) {
        if (m >= 0) v = std::max(v, node_version_[m]);
      }
    }
    return v;
  }

  // The free nodes of element e, in corner order.
  std::vector<int32_t> FreeNodesOf(int32_t e) const {
    const auto& en = mesh_.element_nodes[e];
    std::vector<int32_t> out;
    for (int k = 0; k < Corners(en); ++k) {
      if (Free(en[k])) out.push_back(en[k]);
    }
    return out;
  }

  int RunJointAround(int32_t e, int& optimisations) {
    int moves = 0;
    const auto& en = mesh_.element_nodes[e];
    const int nc = Corners(en);
    std::vector<int32_t> partners = FreeNodesOf(e);
    if (partners.size() >= 3) {  // all free nodes of e together (pairs follow)
      ++optimisations;
      if (OptimiseJoint(partners)) ++moves;
      if (!Fails(e, CornersOf(e))) return moves;
    }
    for (int k = 0; k < nc; ++k) {
      const int32_t n = en[k];
      if (!Free(n)) continue;
      partners.clear();
      for (int32_t i = ring_start_[n]; i < ring_start_[n + 1]; ++i) {
        const auto& fn = mesh_.element_nodes[ring_[i]];
        for (int j = 0; j < Corners(fn); ++j) {
          if (fn[j] != n && Free(fn[j])) partners.push_back(fn[j]);
        }
      }
      std::sort(partners.begin(), partners.end());
      partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
      for (int32_t m : partners) {
        if (!Fails(e, CornersOf(e))) return moves;
        ++optimisations;
        if (OptimiseJoint({n, m})) ++moves;
      }
    }
    if (settings_.repair_moves && Fails(e, CornersOf(e))) {
      const Clock::time_point t0 = Clock::now();
      const int before = optimisations;
      const int m = RepairAround(e, optimisations);
      moves += m;
      repair_optimisations_ += optimisations - before;
      repair_moves_ += m;
      t_repair_ += Seconds(t0, Clock::now());
    }
    return moves;
  }

  // Repair moves for failing element e ("clear the blocker"): for each free node n of e alone,
  // then all free nodes of e together, then those with their chain neighbours (the set S):
  // (1) the position of S that makes e pass with the least harm to the one-rings of S (a grid
  // over the search boxes of S, scored by EvaluateUnionSoft with e as must-pass; no grid point:
  // a descent of e's own badness);
  // (2) at that position, the blockers — elements of the one-rings of S that are inverted,
  // break a constraint that held, or fail the target they passed; (3) a joint move of S and
  // the free nodes of the blockers (at most settings_.repair_max_nodes nodes in all) from
  // that start, minimising EvaluateUnionSoft(e) and accepted under the hard rules. Returns the
  // number of accepted moves.
  int RepairAround(int32_t e, int& optimisations) {
    int moves = 0;
    const std::vector<int32_t> all = FreeNodesOf(e);
    std::vector<std::vector<int32_t>> sets;
    for (int32_t n : all) sets.push_back({n});
    if (all.size() >= 2) sets.push_back(all);
    if (settings_
            .repair_chain) {  // e's free nodes and the free chain neighbours of its curve nodes
      std::vector<int32_t> chain = all;
      for (int32_t n : all) {
        for (int32_t m : {prev_[n], next_[n]}) {
          if (m >= 0 && Free(m) && std::find(chain.begin(), chain.end(), m) == chain.end()) {
            chain.push_back(m);
          }
        }
      }
      if (chain.size() > all.size()) sets.push_back(chain);
    }
    for (const std::vector<int32_t>& set : sets) {
      if (!Fails(e, CornersOf(e))) break;
      ++optimisations;
      if (RepairWith(e, set)) ++moves;
    }
    return moves;
  }

  bool RepairWith(int32_t e, const std::vector<int32_t>& s_nodes) {
    const int dims = BuildSpaces(s_nodes);
    if (dims < 0) return false;
    PrepareUnion(s_nodes);
    std::vector<Vec3> saved(s_nodes.size());
    for (size_t i = 0; i < s_nodes.size(); ++i) saved[i] = mesh_.xyz[s_nodes[i]];
    auto restore = [&] {
      for (size_t i = 0; i < s_nodes.size(); ++i) mesh_.xyz[s_nodes[i]] = saved[i];
    };
    std::vector<Placed> placed(s_nodes.size());
    // (1) Where S makes e pass: a grid over the search boxes of S (settings_.repair_samples
    // points in all), e alone first (not inverted, its own constraints that held, the target),
    // the soft objective only where e passes; the best repair_candidates distinct points are
    // the starts.
    // No such point: a descent of e's own badness from the current position (a descent of the
    // soft objective itself finds no point where e passes).
    std::vector<double> lo(dims), hi(dims), slo(dims), shi(dims);  // box, sampled box
    std::vector<double> size(dims);  // local size of the parameter's node
    for (size_t i = 0, k = 0; i < s_nodes.size(); ++i) {
      for (int d = 0; d < Dims(spaces_[i]); ++d, ++k) {
        lo[k] = spaces_[i].lo[d];
        hi[k] = spaces_[i].hi[d];
        size[k] = spaces_[i].h;
      }
    }
    // Sampled box: ± repair_reach × the node's local size, within the search box.
    for (int k = 0; k < dims; ++k) {
      slo[k] = std::max(lo[k], -settings_.repair_reach * size[k]);
      shi[k] = std::min(hi[k], settings_.repair_reach * size[k]);
    }
    const size_t own = std::lower_bound(union_.begin(), union_.end(), e) - union_.begin();
    if (own >= union_.size() || union_[own] != e) return false;
    if (EvaluateUnion() >= kBarrier) return false;
    std::vector<double> best(dims, 0.0);
    double f_best = kBarrier;
    std::vector<std::pair<double, std::vector<double>>> candidates;
    const int max_candidates = std::max(1, settings_.repair_candidates);
    {
      const int per_axis = std::max(
          2, std::min(settings_.repair_samples_per_axis,
                      static_cast<int>(std::floor(
                          std::pow(std::max(settings_.repair_samples, 1), 1.0 / dims) + 1e-9))));
      std::vector<int> idx(dims, 0);
      std::vector<double> x(dims);
      while (true) {
        for (int k = 0; k < dims; ++k)
          x[k] = slo[k] + (shi[k] - slo[k]) * (idx[k] + 0.5) / per_axis;
        if (SetJoint(s_nodes, x.data(), placed) && PassesAlone(own)) {
          const double f = EvaluateUnionSoft(e);
          if (f < f_best) {
            f_best = f;
            best = x;
          }
          // The best settings_.repair_candidates points, in order.
          // Distinct starts: a point within 1.5 grid steps (in every parameter) of a better
          // kept one is skipped, and replaces the worse kept ones it is that close to.
          auto near = [&](const std::vector<double>& c) {
            for (int k = 0; k < dims; ++k) {
              if (std::abs(c[k] - x[k]) > 1.5 * (shi[k] - slo[k]) / per_axis) return false;
            }
            return true;
          };
          bool skip = false;
          for (const auto& c : candidates) skip = skip || (c.first <= f && near(c.second));
          if (!skip) {
            std::erase_if(candidates, [&](const auto& c) { return near(c.second); });
          }
          if (!skip && (static_cast<int>(candidates.size()) < max_candidates ||
                        f < candidates.back().first)) {
            if (static_cast<int>(candidates.size()) == max_candidates) candidates.pop_back();
            auto at =
                std::upper_bound(candidates.begin(), candidates.end(), f,
                                 [](double v, const std::pair<double, std::vector<double>>& c) {
                                   return v < c.first;
                                 });
            candidates.insert(at, {f, x});
          }
        }
        restore();
        int k = 0;
        while (k < dims && ++idx[k] == per_axis) idx[k++] = 0;
        if (k == dims) break;
      }
    }
    if (f_best >= kBarrier && settings_.repair_own_evaluations > 0) {
      // No grid point: descend e's own badness (its validity and held constraints a barrier).
      double h = 0.0;
      for (const NodeSpace& sp : spaces_) h = std::max(h, sp.h);
      auto own_badness = [&](std::span<const double> x) {
        ++evaluations_;
        double f = kBarrier;
        if (SetJoint(s_nodes, x.data(), placed) && OwnValid(own)) {
          const int nc = Corners(mesh_.element_nodes[e]);
          const std::array<Vec3, 4> c = CornersOf(e);
          f = Badness(
              options_.target,
              MetricValue(options_.target.metric, quality::Corners(c.data(), nc), normals_[e]), nc);
        }
        restore();
        return f;
      };
      optimise::NloptOptions no = settings_.joint;
      no.xtol_abs *= h;
      no.initial_step = 0.25 * h;
      no.max_evaluations = settings_.repair_own_evaluations;
      const std::vector<double> x0(dims, 0.0);
      auto res = optimise::MinimiseNlopt(settings_.joint_method, own_badness, x0, lo, hi, no);
      if (res.ok() && res->fx < kBarrier && SetJoint(s_nodes, res->x.data(), placed) &&
          PassesAlone(own)) {
        f_best = EvaluateUnionSoft(e);
        best = res->x;
        candidates.push_back({f_best, best});
      }
      restore();
    }
    for (const auto& [f, x] : candidates) {
      if (RepairFrom(e, s_nodes, x)) return true;
    }
    return false;
  }

  // Steps (2) and (3) of a repair move from the position x of S, where e passes.
  bool RepairFrom(int32_t e, const std::vector<int32_t>& s_nodes, std::vector<double> best) {
    if (BuildSpaces(s_nodes) < 0) return false;
    PrepareUnion(s_nodes);
    const double f_start = EvaluateUnion();
    if (f_start >= kBarrier) return false;
    std::vector<Vec3> saved(s_nodes.size());
    for (size_t i = 0; i < s_nodes.size(); ++i) saved[i] = mesh_.xyz[s_nodes[i]];
    auto restore = [&] {
      for (size_t i = 0; i < s_nodes.size(); ++i) mesh_.xyz[s_nodes[i]] = saved[i];
    };
    std::vector<Placed> placed(s_nodes.size());
    // (2) The blockers at that position.
    if (!SetJoint(s_nodes, best.data(), placed)) {
      restore();
      return false;
    }
    if (Fails(e, CornersOf(e))) {
      restore();
      return false;
    }
    if (Accept(EvaluateUnion(), f_start)) {  // acceptable as it is
      Commit(s_nodes, placed);
      return true;
    }
    std::vector<int32_t> nodes = s_nodes;
    AddBlockers(e, nodes);
    restore();
    // (3) The joint move of S and the blockers' free nodes; when refused, the blockers at its
    // end point join (settings_.repair_levels times) and it starts again from there.
    std::vector<double> end;
    for (int level = 0;; ++level) {
      best.resize(ParameterCount(nodes), 0.0);
      if (JointMove(nodes, best, e, settings_.repair_polish_evaluations, &end)) return true;
      if (level >= settings_.repair_levels || end.empty()) return false;
      const size_t before = nodes.size();
      if (BuildSpaces(nodes) < 0) return false;
      PrepareUnion(nodes);
      std::vector<Vec3> kept(nodes.size());
      for (size_t i = 0; i < nodes.size(); ++i) kept[i] = mesh_.xyz[nodes[i]];
      std::vector<Placed> at_end(nodes.size());
      const bool placed_ok = SetJoint(nodes, end.data(), at_end);
      if (placed_ok) AddBlockers(e, nodes);
      for (size_t i = 0; i < before; ++i) mesh_.xyz[nodes[i]] = kept[i];
      if (!placed_ok || nodes.size() == before) return false;
      best = end;
    }
  }

  // Appends to `nodes` the free nodes of the union elements (PrepareUnion; mesh_.xyz holding
  // a candidate) other than e that Blocks, up to settings_.repair_max_nodes nodes in all.
  void AddBlockers(int32_t e, std::vector<int32_t>& nodes) const {
    for (size_t i = 0; i < union_.size(); ++i) {
      const int32_t f = union_[i];
      if (f == e || !Blocks(i)) continue;
      const auto& fn = mesh_.element_nodes[f];
      for (int k = 0; k < Corners(fn); ++k) {
        if (static_cast<int>(nodes.size()) >= settings_.repair_max_nodes) return;
        if (Free(fn[k]) && std::find(nodes.begin(), nodes.end(), fn[k]) == nodes.end()) {
          nodes.push_back(fn[k]);
        }
      }
    }
  }

  int ParameterCount(const std::vector<int32_t>& nodes) const {
    int total = 0;
    for (int32_t n : nodes) total += binding_.locations()[n].dim == EntityDim::kFace ? 2 : 1;
    return total;
  }

  // Union element i (mesh_.xyz holding a candidate) passes the target, is not inverted and
  // keeps its constraints that held.
  bool PassesAlone(size_t i) const {
    return !Fails(union_[i], CornersOf(union_[i])) && OwnValid(i);
  }
  // Union element i is not inverted and keeps its constraints that held.
  bool OwnValid(size_t i) const {
    const int32_t e = union_[i];
    const std::array<Vec3, 4> c = CornersOf(e);
    return KeepsHeld(i, quality::Corners(c.data(), Corners(mesh_.element_nodes[e])), normals_[e]);
  }
  // Union element i with corners p and reference normal n is not inverted and keeps every
  // bound in force on it (union_bounds_: what held before, see AppendBoundsInForce).
  bool KeepsHeld(size_t i, const quality::Corners& p, const Vec3& n) const {
    return !quality::IsInverted(p, n) && KeepsEdges(union_[i], p) &&
           MeetsBounds(union_bounds_.data() + union_bounds_start_[i],
                       union_bounds_.data() + union_bounds_start_[i + 1], p, n);
  }

  // Union element i (PrepareUnion; mesh_.xyz holding a candidate) is inverted, breaks a
  // constraint that held, or fails the target it passed.
  bool Blocks(size_t i) const {
    return !OwnValid(i) || (!union_failed_[i] && Fails(union_[i], CornersOf(union_[i])));
  }

  void set_objective(Objective o) { objective_ = o; }
  long long evaluations() const { return evaluations_; }
  int repair_optimisations() const { return repair_optimisations_; }
  int repair_moves() const { return repair_moves_; }
  double t_repair() const { return t_repair_; }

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
  std::vector<MetricBound> ring_bounds_;  // the ring elements' bounds in force (RingElement)
  std::vector<NodeSpace> spaces_;
  std::vector<int32_t> union_;
  std::vector<MetricBound> union_bounds_;  // union element i's: [start[i], start[i + 1])
  std::vector<int> union_bounds_start_;
  std::vector<uint8_t> moving_;  // per node: moved by the candidates evaluated next
  std::vector<double> edge_floor_;  // per element: the shortest edge it may have (empty: none)
  std::vector<int32_t> moving_list_;
  std::vector<int> offsets_;
  // Versions for skipping repeated refused joint moves (OptimiseJointAround).
  std::vector<uint64_t> node_version_, joint_refused_at_;
  uint64_t version_clock_ = 0;
  int repair_optimisations_ = 0, repair_moves_ = 0;
  double t_repair_ = 0.0;
  std::vector<int32_t> region_, region_inner_;
  std::vector<uint8_t> union_failed_;  // union element failed the target before the move
  int union_failing_ = 0;
  optimise::SearchPolygon polygon_;
  Objective objective_ = Objective::kSum;
  int ring_failing_ = 0;  // one-ring elements failing the target before the move
  long long evaluations_ = 0;
};

}  // namespace

namespace {

// Calls f(element, value) with the target metric of every element the target applies to.
template <typename F>
void ForEachTargetValue(const ShellMesh& mesh, quality::Metric metric,
                        const std::vector<Vec3>& reference_normals, F f) {
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const auto& en = mesh.element_nodes[e];
    const int nc = Corners(en);
    if (!Applies(metric, nc)) continue;
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[en[k]];
    const Vec3 n = e < static_cast<int32_t>(reference_normals.size())
                       ? reference_normals[e]
                       : quality::DefaultReferenceNormal(quality::Corners(c.data(), nc));
    f(e, MetricValue(metric, quality::Corners(c.data(), nc), n));
  }
}

}  // namespace

MetricBound ConstraintBoundFor(const MetricBound& c, int corners, const quality::Thresholds& th) {
  MetricBound b = c;
  if (corners == 3 && ((c.metric == quality::Metric::kMinAngle && !th.min_angle_overridden) ||
                       (c.metric == quality::Metric::kMaxAngle && !th.max_angle_overridden))) {
    b.value = th.For(c.metric, 3);
  }
  return b;
}

int CountFailing(const ShellMesh& mesh, const MetricBound& target,
                 const std::vector<Vec3>& reference_normals) {
  int failing = 0;
  ForEachTargetValue(mesh, target.metric, reference_normals,
                     [&](int32_t, double v) { failing += !target.Holds(v); });
  return failing;
}

std::vector<int32_t> FailingElements(const ShellMesh& mesh, const MetricBound& target,
                                     const std::vector<Vec3>& reference_normals) {
  std::vector<int32_t> failing;
  ForEachTargetValue(mesh, target.metric, reference_normals, [&](int32_t e, double v) {
    if (!target.Holds(v)) failing.push_back(e);
  });
  return failing;
}

double WorstTargetValue(const ShellMesh& mesh, const MetricBound& target,
                        const std::vector<Vec3>& reference_normals) {
  const bool less = target.comparison == MetricBound::Comparison::kLess;
  double worst = std::numeric_limits<double>::quiet_NaN();
  ForEachTargetValue(mesh, target.metric, reference_normals, [&](int32_t, double v) {
    if (std::isnan(worst) || (less ? v > worst : v < worst)) worst = v;
  });
  return worst;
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
  RETURN_IF_ERROR(ValidateLocalSmoothOptions(options));
  if (!options.reference_min_edge.empty() &&
      options.reference_min_edge.size() != static_cast<size_t>(mesh.NumElements())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "RunLocalSmoothing: reference_min_edge has ", options.reference_min_edge.size(),
        " values but the mesh has ", mesh.NumElements(), " elements"));
  }
  ASSIGN_OR_RETURN(std::vector<Vec3> normals,
                   quality::ComputeReferenceNormals(mesh, binding.geometry().brep));
  LocalOptimiserSettings active = settings;  // the repair search widens at a restart
  Smoother smoother(mesh, binding, options, thresholds, active, std::move(normals));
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
  // Objective schedule: Σ b² (eq. 16) until an iteration does not reduce the failing count,
  // then the count objective (when enabled) until it stalls, then the worst value (eq. 17);
  // the last iteration always uses eq. 17.
  Objective phase = Objective::kSum;
  int restarts = 0;  // times the schedule went back from the count objective to Σ b²
  std::vector<int32_t> face_nodes, edge_nodes;
  for (int it = 0; it < options.iterations; ++it) {
    if (failing.empty()) {
      stats.stop_reason = "no_failures";
      break;
    }
    if (IsCancelled(cancel)) return absl::CancelledError("local smoothing cancelled");
    const Objective objective = it == options.iterations - 1 ? Objective::kWorst : phase;
    smoother.set_objective(objective);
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
    Clock::time_point t2 = Clock::now();
    stats.t_edge_optimisation += Seconds(t1, t2);
    if (objective != Objective::kSum && settings.joint_moves) {
      for (int32_t e : smoother.FailingElements()) {
        if (IsCancelled(cancel)) return absl::CancelledError("local smoothing cancelled");
        const int m = smoother.OptimiseJointAround(e, stats.joint_optimisations);
        moved += m;
        stats.joint_moves += m;
      }
      stats.t_joint_optimisation += Seconds(t2, Clock::now());
    }
    const size_t failing_previous = failing.size();
    failing = smoother.FailingElements();
    emit(it + 1, static_cast<int>(failing.size()));
    if (moved == 0 && objective == Objective::kWorst) {
      stats.stop_reason = failing.empty() ? "no_failures" : "no_progress";
      break;
    }
    // The objective has stalled: move on to the next of the schedule (each fixes elements the
    // previous one no longer reaches).
    const bool stalled = phase == Objective::kSum
                             ? failing.size() * 20 > failing_previous * 19  // < 5 % fewer
                             : failing.size() >= failing_previous;
    if (stalled) {
      if (phase == Objective::kSum && settings.count_objective) {
        phase = Objective::kCount;
      } else if (phase == Objective::kCount && restarts < settings.restarts) {
        ++restarts;
        phase = Objective::kSum;
        active.repair_samples = settings.restart_repair_samples;
        active.repair_reach = settings.restart_repair_reach;
        smoother.ForgetRefusals();
      } else {
        phase = Objective::kWorst;
      }
    }
  }
  if (failing.empty()) stats.stop_reason = "no_failures";
  stats.failing_after = static_cast<int>(failing.size());
  stats.evaluations = smoother.evaluations();
  stats.repair_optimisations = smoother.repair_optimisations();
  stats.repair_moves = smoother.repair_moves();
  stats.t_repair = smoother.t_repair();
  stats.t_total = Seconds(start, Clock::now());
  return stats;
}

}  // namespace shellsmooth
