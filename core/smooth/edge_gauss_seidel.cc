// The edge stage's local scheme (core/smooth/edge_smoother.h): Gauss–Seidel node by node along
// the tangent lines, with the neighbours' latest positions, step halving on a refused move.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "core/smooth/edge_smoother_pass.h"

namespace shellsmooth {

void EdgeSmoother::GaussSeidel(Pass& pass) const {
  const EdgeSmoothOptions& opt = options_;
  const std::span<const Vec3> xyz = pass.xyz;
  std::vector<Vec3>& work = pass.work;
  const size_t num_slots = slot_node_.size();
  std::vector<double> h(num_slots, 0.0);  // shortest neighbour distance at x_i0
  if (opt.gauss_seidel_rel_tolerance > 0.0) {
    for (int32_t s : pass.free_slots) {
      const size_t si = static_cast<size_t>(s);
      const Vec3& x0 = xyz[static_cast<size_t>(slot_node_[si])];
      double hmin = std::numeric_limits<double>::infinity();
      for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k) {
        hmin = std::min(hmin,
                        (xyz[static_cast<size_t>(nbr_node_[static_cast<size_t>(k)])] - x0).norm());
      }
      h[si] = hmin;
    }
  }
  for (int sweep = 0; sweep < opt.gauss_seidel_sweeps; ++sweep) {
    ++pass.stats->gauss_seidel_sweeps;
    double max_rel = 0.0;
    for (int32_t s : pass.free_slots) {
      const size_t si = static_cast<size_t>(s);
      const size_t node = static_cast<size_t>(slot_node_[si]);
      const Vec3& x0 = xyz[node];
      const Vec3& t = pass.tangent[si];
      double sum_alpha = 0.0;
      double sum_diag = 0.0;
      double num = 0.0;
      for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k) {
        const double alpha = nbr_alpha_[static_cast<size_t>(k)];
        sum_alpha += alpha;
        sum_diag += nbr_diag_[static_cast<size_t>(k)];
        num += alpha * t.dot(work[static_cast<size_t>(nbr_node_[static_cast<size_t>(k)])] - x0);
      }
      const double step_s = num / (sum_diag + opt.beta * sum_alpha);
      const Vec3 step = opt.gauss_seidel_relaxation * (x0 + step_s * t - work[node]);
      if (step.squaredNorm() == 0.0) continue;
      double factor = 1.0;
      bool accepted =
          !pass.checks || Acceptable(pass, si, work[node] + step, std::span<const Vec3>(work));
      for (int halving = 0; !accepted && halving < opt.max_step_halvings; ++halving) {
        factor *= 0.5;
        accepted = Acceptable(pass, si, work[node] + factor * step, std::span<const Vec3>(work));
      }
      if (!accepted) {
        pass.refused[si] = 1;
        continue;
      }
      if (factor < 1.0) pass.shortened[si] = 1;
      work[node] += factor * step;
      if (h[si] > 0.0) max_rel = std::max(max_rel, factor * step.norm() / h[si]);
    }
    if (opt.gauss_seidel_rel_tolerance > 0.0 && max_rel <= opt.gauss_seidel_rel_tolerance) {
      break;
    }
  }
}

}  // namespace shellsmooth
