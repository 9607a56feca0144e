// Static bounding-volume hierarchy of axis-aligned boxes in D dimensions (D = 2 for uv, 3 for
// model space): the spatial index behind CurveLocator, FaceLocator and UvLocator (paper §4.2,
// §4.5; docs/architecture.md "core/ modules").
//
// Why our own tree and not Boost.Geometry's rtree or nanoflann (measurements: docs/benchmarks.md
// "Spatial index"):
// * nanoflann indexes points only: the closest facet is not the facet of the closest vertex,
//   so it would need a k-NN + verification loop with no exactness bound.
// * Boost rtree builds its indexes faster, but answers the exact closest-facet query more slowly;
//   queries dominate (every node, every iteration) while the build happens once.
// * This tree: one flat node array built by median splits (O(n log n), no per-node
//   allocation), a depth-first closest query (nearer child first, pruned by the exact box
//   distance against the best primitive so far) that accepts a starting bound (hint facet), and
//   a containment traversal with a caller predicate (uv point location) — no Boost in core.
//
// Thread safety: immutable after construction; all queries are const and use only stack
// memory, so any number of threads may query one tree concurrently.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace shellsmooth {

template <int D>
class AabbTree {
 public:
  using Point = Eigen::Matrix<double, D, 1>;
  struct Box {
    Point lo = Point::Constant(std::numeric_limits<double>::infinity());
    Point hi = Point::Constant(-std::numeric_limits<double>::infinity());
    void Extend(const Point& p) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    void Extend(const Box& b) {
      lo = lo.cwiseMin(b.lo);
      hi = hi.cwiseMax(b.hi);
    }
  };

  // Largest number of primitives in one leaf.
  static constexpr int kLeafSize = 4;

  AabbTree() = default;

  // Builds the tree over `boxes` (primitive i has box i). Primitives with empty or non-finite
  // boxes are still indexed (their box simply never matches a finite query).
  explicit AabbTree(std::span<const Box> boxes) {
    const int32_t n = static_cast<int32_t>(boxes.size());
    if (n == 0) return;
    std::vector<Item> items(n);
    for (int32_t i = 0; i < n; ++i) items[i] = {0.5 * (boxes[i].lo + boxes[i].hi), i};
    nodes_.reserve(2 * static_cast<size_t>(n / kLeafSize + 1));
    Build(boxes, items, 0, n);
    order_.resize(n);
    for (int32_t i = 0; i < n; ++i) order_[i] = items[i].prim;
  }

  int32_t size() const { return static_cast<int32_t>(order_.size()); }
  bool empty() const { return order_.empty(); }

  // Squared distance from p to box b (0 inside).
  static double BoxDistanceSq(const Point& p, const Point& lo, const Point& hi) {
    double d = 0.0;
    for (int k = 0; k < D; ++k) {
      const double e = std::max({lo[k] - p[k], 0.0, p[k] - hi[k]});
      d += e * e;
    }
    return d;
  }

  // Closest primitive to p. `distance_sq(i)` returns the exact squared distance from p to
  // primitive i. Primitives whose box lies farther than sqrt(bound_sq) are skipped; returns
  // {-1, bound_sq} when none is closer than that bound. Ties keep the first found.
  template <class DistanceSq>
  std::pair<int32_t, double> Closest(const Point& p, DistanceSq&& distance_sq,
                                     double bound_sq = std::numeric_limits<double>::infinity(),
                                     int32_t best = -1) const {
    if (nodes_.empty()) return {best, bound_sq};
    double best_sq = bound_sq;
    std::array<std::pair<int32_t, double>, kMaxStack> stack;
    int top = 0;
    stack[top++] = {0, BoxDistanceSq(p, nodes_[0].lo, nodes_[0].hi)};
    while (top > 0) {
      const auto [ni, nd] = stack[--top];
      if (nd >= best_sq) continue;
      const Node& node = nodes_[ni];
      if (node.count > 0) {
        for (int32_t j = node.first; j < node.first + node.count; ++j) {
          const int32_t prim = order_[j];
          const double d = distance_sq(prim);
          if (d < best_sq) {
            best_sq = d;
            best = prim;
          }
        }
        continue;
      }
      const int32_t left = ni + 1, right = node.first;
      const double dl = BoxDistanceSq(p, nodes_[left].lo, nodes_[left].hi);
      const double dr = BoxDistanceSq(p, nodes_[right].lo, nodes_[right].hi);
      // Push the farther child first so the nearer one is searched first.
      if (dl <= dr) {
        if (dr < best_sq) stack[top++] = {right, dr};
        if (dl < best_sq) stack[top++] = {left, dl};
      } else {
        if (dl < best_sq) stack[top++] = {left, dl};
        if (dr < best_sq) stack[top++] = {right, dr};
      }
    }
    return {best, best_sq};
  }

  // Calls visit(i) for every primitive whose box, grown by `pad` on every side, contains p,
  // until visit returns true; returns whether it did.
  template <class Visit>
  bool VisitContaining(const Point& p, double pad, Visit&& visit) const {
    if (nodes_.empty()) return false;
    std::array<int32_t, kMaxStack> stack;
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      bool inside = true;
      for (int k = 0; k < D; ++k) {
        inside = inside && p[k] >= node.lo[k] - pad && p[k] <= node.hi[k] + pad;
      }
      if (!inside) continue;
      if (node.count > 0) {
        for (int32_t j = node.first; j < node.first + node.count; ++j) {
          if (visit(order_[j])) return true;
        }
        continue;
      }
      const int32_t self = static_cast<int32_t>(&node - nodes_.data());
      stack[top++] = node.first;
      stack[top++] = self + 1;
    }
    return false;
  }

 private:
  // Median splits halve the primitive count at every level, so the depth is at most
  // log2(2^31) = 31 and the DFS stack never holds more than depth + 1 entries.
  static constexpr int kMaxStack = 64;

  struct Node {
    Point lo, hi;
    int32_t first = 0;  // leaf: first position in order_; inner: index of the right child
    int32_t count = 0;  // leaf: number of primitives (> 0); inner: 0 (left child = index + 1)
  };

  struct Item {
    Point centre;
    int32_t prim;
  };

  // Builds the subtree of items[begin, end) and returns its node index. Splits at the median
  // of the box centres along the axis where the centres spread most; node boxes are the
  // unions of the children's boxes (bottom-up).
  int32_t Build(std::span<const Box> boxes, std::vector<Item>& items, int32_t begin,
                int32_t end) {
    const int32_t index = static_cast<int32_t>(nodes_.size());
    nodes_.emplace_back();
    if (end - begin <= kLeafSize) {
      Box box;
      for (int32_t j = begin; j < end; ++j) box.Extend(boxes[items[j].prim]);
      nodes_[index].lo = box.lo;
      nodes_[index].hi = box.hi;
      nodes_[index].first = begin;
      nodes_[index].count = end - begin;
      return index;
    }
    Box centre_box;
    for (int32_t j = begin; j < end; ++j) centre_box.Extend(items[j].centre);
    int axis = 0;
    const Point extent = centre_box.hi - centre_box.lo;
    for (int k = 1; k < D; ++k) {
      if (extent[k] > extent[axis]) axis = k;
    }
    const int32_t mid = begin + (end - begin) / 2;
    std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                     [axis](const Item& a, const Item& b) {
                       return a.centre[axis] < b.centre[axis];
                     });
    const int32_t left = Build(boxes, items, begin, mid);
    const int32_t right = Build(boxes, items, mid, end);
    nodes_[index].lo = nodes_[left].lo.cwiseMin(nodes_[right].lo);
    nodes_[index].hi = nodes_[left].hi.cwiseMax(nodes_[right].hi);
    nodes_[index].first = right;
    nodes_[index].count = 0;
    return index;
  }

  std::vector<Node> nodes_;
  std::vector<int32_t> order_;  // primitive indices, leaves refer to ranges of it
};

}  // namespace shellsmooth
