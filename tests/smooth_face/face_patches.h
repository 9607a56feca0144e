// Mesh-zoo fixtures for the face smoother tests and bench: structured quad grids (optionally
// graded and partly split into triangles), an equilateral triangle lattice and small fans.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "core/smooth/face_smoother.h"

namespace shellsmooth::testing {

// Grid of (xs.size()-1) × (ys.size()-1) quads with nodes (xs[i], ys[j]), node id j*nx1+i; the
// boundary is fixed. Quads for which split(i, j) is true become two triangles.
inline FacePatch MakeGrid(const std::vector<double>& xs, const std::vector<double>& ys,
                          const std::function<bool(int, int)>& split = {}) {
  FacePatch p;
  const int nx1 = static_cast<int>(xs.size()), ny1 = static_cast<int>(ys.size());
  for (int j = 0; j < ny1; ++j) {
    for (int i = 0; i < nx1; ++i) {
      p.uv.emplace_back(xs[i], ys[j]);
      p.fixed.push_back(i == 0 || j == 0 || i == nx1 - 1 || j == ny1 - 1 ? 1 : 0);
    }
  }
  auto id = [&](int i, int j) { return j * nx1 + i; };
  for (int j = 0; j + 1 < ny1; ++j) {
    for (int i = 0; i + 1 < nx1; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (split && split(i, j)) {
        p.elements.push_back({a, b, c, -1});
        p.elements.push_back({a, c, d, -1});
      } else {
        p.elements.push_back({a, b, c, d});
      }
    }
  }
  return p;
}

inline std::vector<double> Uniform(int n, double h) {
  std::vector<double> v(n + 1);
  for (int i = 0; i <= n; ++i) v[i] = i * h;
  return v;
}

// Hexagonal patch of equilateral triangles with unit edges and `radius` rings; rim fixed.
inline FacePatch MakeTriangleLattice(int radius) {
  FacePatch p;
  auto inside = [&](int q, int r) {
    return std::abs(q) <= radius && std::abs(r) <= radius && std::abs(q + r) <= radius;
  };
  const int w = 2 * radius + 1;
  std::vector<int> id(w * w, -1);
  auto key = [&](int q, int r) { return (q + radius) * w + (r + radius); };
  for (int q = -radius; q <= radius; ++q) {
    for (int r = -radius; r <= radius; ++r) {
      if (!inside(q, r)) continue;
      id[key(q, r)] = static_cast<int>(p.uv.size());
      p.uv.emplace_back(q + 0.5 * r, std::sqrt(3.0) / 2.0 * r);
      const int ring = std::max({std::abs(q), std::abs(r), std::abs(q + r)});
      p.fixed.push_back(ring == radius ? 1 : 0);
    }
  }
  for (int q = -radius; q <= radius; ++q) {
    for (int r = -radius; r <= radius; ++r) {
      if (inside(q, r) && inside(q + 1, r) && inside(q, r + 1)) {
        p.elements.push_back({id[key(q, r)], id[key(q + 1, r)], id[key(q, r + 1)], -1});
      }
      if (inside(q + 1, r) && inside(q + 1, r + 1) && inside(q, r + 1)) {
        p.elements.push_back({id[key(q + 1, r)], id[key(q + 1, r + 1)], id[key(q, r + 1)], -1});
      }
    }
  }
  return p;
}

// Moves every free node by a uniform random offset in [-amp, amp]² (fixed seed).
inline void Perturb(FacePatch& p, double amp, unsigned seed = 12345) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amp, amp);
  for (size_t i = 0; i < p.uv.size(); ++i) {
    const double du = u(rng), dv = u(rng);
    if (!p.fixed[i]) p.uv[i] += Vec2(du, dv);
  }
}

inline bool AllValid(const FacePatch& p) {
  for (const auto& el : p.elements) {
    if (!IsElementValidInUv(p.uv, el)) return false;
  }
  return true;
}

}  // namespace shellsmooth::testing
