// HeldConstraints and StrongRepair (tools/failure_classes/failure_classes.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "core/optimise/local_smoother.h"
#include "core/optimise/nlopt_minimiser.h"
#include "core/quality/metrics.h"
#include "tools/failure_classes/failure_classes.h"

namespace shellsmooth::diagnostics {

// Per element: which constraint bounds hold (bit i), in force as RunLocalSmoothing applies them.
std::vector<uint32_t> HeldConstraints(const ShellMesh& mesh, const LocalSmoothOptions& options,
                                      const quality::Thresholds& thresholds,
                                      const std::vector<Vec3>& normals) {
  std::vector<uint32_t> held(mesh.NumElements(), 0);
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int nc = mesh.NumCorners(e);
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
    const quality::Corners p(c.data(), nc);
    for (size_t i = 0; i < options.constraints.size(); ++i) {
      if (nc == 3 && !quality::AppliesToTriangles(options.constraints[i].metric)) continue;
      const MetricBound b = ConstraintBoundFor(options.constraints[i], nc, thresholds);
      if (b.Holds(MetricValue(b.metric, p, normals[e]))) held[e] |= 1u << i;
    }
  }
  return held;
}

absl::StatusOr<std::vector<int>> StrongRepair(ShellMesh& mesh,
                                              std::shared_ptr<const PreparedGeometry> geometry,
                                              const std::vector<Vec3>& normals,
                                              const ClassifyOptions& co, bool add_neighbour_node,
                                              int max_passes) {
  const LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  std::vector<int> fixed_per_pass;
  for (int pass = 0; pass < max_passes; ++pass) {
    absl::StatusOr<MeshBinding> binding = MeshBinding::Bind(mesh, geometry);
    if (!binding.ok()) return binding.status();
    FailureAnalyser a{mesh, *binding, options, thresholds, normals, {}, {}, {}};
    a.Fill(HeldConstraints(mesh, options, thresholds, normals));
    auto is_free = [&](int32_t n) { return binding->locations()[n].dim != EntityDim::kVertex; };
    std::vector<bool> touched(mesh.NumNodes(), false);
    std::vector<Vec3> next = mesh.xyz;
    int fixed = 0;
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      if (a.passed[e]) continue;
      std::vector<int32_t> own;
      for (int k = 0; k < mesh.NumCorners(e); ++k) {
        if (is_free(mesh.element_nodes[e][k])) own.push_back(mesh.element_nodes[e][k]);
      }
      if (own.empty()) continue;
      std::vector<std::vector<int32_t>> node_sets{own};
      if (add_neighbour_node) {
        std::vector<int32_t> seen = own;
        for (int32_t n : own) {
          for (int32_t f : a.ring[n]) {
            for (int k = 0; k < mesh.NumCorners(f); ++k) {
              const int32_t m = mesh.element_nodes[f][k];
              if (!is_free(m) || std::find(seen.begin(), seen.end(), m) != seen.end()) continue;
              seen.push_back(m);
              node_sets.push_back(own);
              node_sets.back().push_back(m);
            }
          }
        }
      }
      for (const std::vector<int32_t>& nodes : node_sets) {
        int dims = 0;
        bool clear = true;
        for (int32_t n : nodes) {
          dims += binding->locations()[n].dim == EntityDim::kCurve ? 1 : 2;
          clear = clear && !touched[n];
        }
        if (!clear || dims > 6) continue;
        std::vector<int32_t> must_pass{e}, must_be_allowed;
        for (int32_t n : nodes) {
          for (int32_t f : a.ring[n]) {
            if (std::find(must_pass.begin(), must_pass.end(), f) != must_pass.end() ||
                std::find(must_be_allowed.begin(), must_be_allowed.end(), f) !=
                    must_be_allowed.end()) {
              continue;
            }
            (a.passed[f] ? must_pass : must_be_allowed).push_back(f);
          }
        }
        std::vector<Vec3> at;
        if (!AllCanPass(a, nodes, must_pass, co, static_cast<unsigned>(e), must_be_allowed, &at) ||
            at.size() != nodes.size()) {
          continue;
        }
        for (size_t i = 0; i < nodes.size(); ++i) next[nodes[i]] = at[i];
        for (int32_t n : nodes) {
          for (int32_t f : a.ring[n]) {
            for (int k = 0; k < mesh.NumCorners(f); ++k) touched[mesh.element_nodes[f][k]] = true;
          }
        }
        ++fixed;
        if (co.verbose) std::printf("  strong repair: e%d with %zu nodes\n", e, nodes.size());
        break;
      }
    }
    mesh.xyz = std::move(next);
    fixed_per_pass.push_back(fixed);
    if (fixed == 0) break;
  }
  return fixed_per_pass;
}

}  // namespace shellsmooth::diagnostics
