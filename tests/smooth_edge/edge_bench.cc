// Timing of the edge smoother (not a ctest): ~22k chain nodes, like the paper's 22120 edge
// nodes (Table 2). 100 open chains of 222 nodes on helical arcs, each chain node joined by
// element edges to its chain neighbours and to one face node on either side (a manifold
// edge between two quad strips). Prints per-call times of both schemes.
//
// Usage: edge_bench [chains] [nodes_per_chain]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "core/smooth/edge_smoother.h"
#include "core/smooth/hermite_lift.h"

namespace {

using shellsmooth::EdgeChain;
using shellsmooth::EdgeSmoother;
using shellsmooth::EdgeSmoothOptions;
using shellsmooth::EdgeSmoothResult;
using shellsmooth::EdgeSmoothScheme;
using shellsmooth::Vec3;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void Apply(const std::vector<EdgeChain>& chains, const EdgeSmoothResult& r,
           std::vector<Vec3>& xyz) {
  for (size_t c = 0; c < chains.size(); ++c) {
    for (size_t k = 0; k < chains[c].nodes.size(); ++k) {
      xyz[static_cast<size_t>(chains[c].nodes[k])] = r.chains[c].xyz[k];
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int num_chains = argc > 1 ? std::atoi(argv[1]) : 100;
  const int per_chain = argc > 2 ? std::atoi(argv[2]) : 222;
  if (num_chains < 1 || per_chain < 3) {
    std::fprintf(stderr, "usage: edge_bench [chains >= 1] [nodes_per_chain >= 3]\n");
    return 2;
  }
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<Vec3> xyz;
  std::vector<std::vector<int32_t>> nbrs;
  auto add = [&](const Vec3& p) {
    xyz.push_back(p);
    nbrs.emplace_back();
    return static_cast<int32_t>(xyz.size()) - 1;
  };
  auto edge = [&](int32_t a, int32_t b) {
    nbrs[static_cast<size_t>(a)].push_back(b);
    nbrs[static_cast<size_t>(b)].push_back(a);
  };
  std::vector<EdgeChain> chains;
  for (int c = 0; c < num_chains; ++c) {
    const double radius = 50.0 + c;
    EdgeChain chain;
    std::vector<int32_t> left;
    std::vector<int32_t> right;
    for (int k = 0; k < per_chain; ++k) {
      const double u = (k + (k > 0 && k + 1 < per_chain ? jitter(rng) : 0.0)) / (per_chain - 1);
      const double phi = 1.5 * u;
      const Vec3 p(radius * std::cos(phi), radius * std::sin(phi), 10.0 * c + 5.0 * u);
      const Vec3 radial(std::cos(phi), std::sin(phi), 0.0);
      chain.nodes.push_back(add(p));
      left.push_back(add(p + 0.6 * radial + Vec3(0, 0, 0.1 * jitter(rng))));
      right.push_back(add(p - 0.6 * radial + Vec3(0, 0, 0.1 * jitter(rng))));
    }
    for (int k = 0; k < per_chain; ++k) {
      const size_t kk = static_cast<size_t>(k);
      edge(chain.nodes[kk], left[kk]);
      edge(chain.nodes[kk], right[kk]);
      if (k + 1 < per_chain) {
        edge(chain.nodes[kk], chain.nodes[kk + 1]);
        edge(left[kk], left[kk + 1]);
        edge(right[kk], right[kk + 1]);
      }
    }
    chains.push_back(std::move(chain));
  }
  std::vector<int32_t> offsets = {0};
  std::vector<int32_t> indices;
  for (const auto& list : nbrs) {
    indices.insert(indices.end(), list.begin(), list.end());
    offsets.push_back(static_cast<int32_t>(indices.size()));
  }
  const shellsmooth::NodeAdjacency adjacency{offsets, indices};
  const int32_t num_nodes = static_cast<int32_t>(xyz.size());
  std::printf("edge_bench: %d chains x %d nodes = %d chain nodes, %d mesh nodes\n", num_chains,
              per_chain, num_chains * per_chain, num_nodes);

  struct Case {
    const char* name;
    EdgeSmoothScheme scheme;
    int sweeps;
    int64_t direct_max_nnz;
    shellsmooth::EdgeDirectSolver direct = shellsmooth::EdgeDirectSolver::kSuperLu;
  };
  const Case cases[] = {
      {"global SuperLU", EdgeSmoothScheme::kGlobalSystem, 1, 1'000'000},
      {"global LDLT", EdgeSmoothScheme::kGlobalSystem, 1, 1'000'000,
       shellsmooth::EdgeDirectSolver::kSimplicialLdlt},
      {"global CG", EdgeSmoothScheme::kGlobalSystem, 1, 0},
      {"local GS 1 sweep", EdgeSmoothScheme::kLocalGaussSeidel, 1, 0},
      {"local GS 10 sweeps", EdgeSmoothScheme::kLocalGaussSeidel, 10, 0},
  };
  for (const Case& bench : cases) {
    EdgeSmoothOptions opt;
    opt.scheme = bench.scheme;
    opt.gauss_seidel_sweeps = bench.sweeps;
    opt.direct_solver_max_nonzeros = bench.direct_max_nnz;
    opt.direct_solver = bench.direct;
    opt.min_edge_length = 1e-3;
    const auto t0 = Clock::now();
    auto smoother = EdgeSmoother::Create(chains, adjacency, num_nodes, xyz, {}, opt);
    const auto t1 = Clock::now();
    if (!smoother.ok()) {
      std::fprintf(stderr, "%s\n", smoother.status().ToString().c_str());
      return 1;
    }
    std::vector<Vec3> work = xyz;
    std::printf("%-20s create %.4f s\n", bench.name, Seconds(t0, t1));
    // The machine is shared: report the first call and the minimum of the later ones (the
    // least disturbed by preemption) besides every call.
    constexpr int kIterations = 8;
    double first = 0.0;
    double best_later = 1e30;
    for (int it = 0; it < kIterations; ++it) {
      const auto a = Clock::now();
      auto r = smoother->Smooth(work);
      const auto b = Clock::now();
      if (!r.ok()) {
        std::fprintf(stderr, "%s\n", r.status().ToString().c_str());
        return 1;
      }
      double max_move = 0.0;
      for (const auto& c : r->chains) max_move = std::max(max_move, c.max_move);
      std::printf(
          "  iteration %d: %.4f s  free %d  nnz %lld  reused %d  solver-iters %d  residual "
          "%.1e  max move %.3e  [setup %.4f solve %.4f checks %.4f]\n",
          it, Seconds(a, b), r->stats.free_nodes, static_cast<long long>(r->stats.nonzeros),
          r->stats.pattern_reused ? 1 : 0, r->stats.solver_iterations, r->stats.solver_residual,
          max_move, r->stats.t_setup_s, r->stats.t_solve_s, r->stats.t_checks_s);
      Apply(chains, *r, work);
      if (it == 0) {
        first = Seconds(a, b);
      } else {
        best_later = std::min(best_later, Seconds(a, b));
      }
    }
    std::printf("  => %s: first call %.4f s, later calls (min of %d) %.4f s\n", bench.name, first,
                kIterations - 1, best_later);
  }
  // Hermite lift of every chain node position on a fine polyline per chain.
  {
    const auto a = Clock::now();
    double worst = 0.0;
    int64_t lifts = 0;
    for (int c = 0; c < num_chains; ++c) {
      std::vector<Vec3> poly;
      const double radius = 50.0 + c;
      for (int k = 0; k <= 2 * per_chain; ++k) {
        const double u = static_cast<double>(k) / (2 * per_chain);
        poly.emplace_back(radius * std::cos(1.5 * u), radius * std::sin(1.5 * u),
                          10.0 * c + 5.0 * u);
      }
      auto curve = shellsmooth::HermiteCurve::Create(poly, false);
      if (!curve.ok()) return 1;
      worst = std::max(worst, curve->MaxDeviationFromPolyline().max_deviation);
      for (int32_t k = 0; k < curve->num_segments(); ++k) {
        auto p = curve->Lift({k, 0.37});
        if (!p.ok()) return 1;
        ++lifts;
      }
    }
    const auto b = Clock::now();
    std::printf("hermite: %lld lifts + curve set-up %.4f s, max deviation from polylines %.3e\n",
                static_cast<long long>(lifts), Seconds(a, b), worst);
  }
  return 0;
}
