// Repair moves of the local stage (core/optimise/local_smoother.h, "Repair moves", "clear the
// blocker"): for an element still failing after its joint moves, a position of a node set S
// where it passes, the elements that then block, and a joint move of S and the blockers.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <utility>
#include <vector>

#include "core/optimise/local_smoother_state.h"

namespace shellsmooth::local_smoothing {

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
int Smoother::RepairAround(int32_t e, int& optimisations) {
  int moves = 0;
  const std::vector<int32_t> all = FreeNodesOf(e);
  std::vector<std::vector<int32_t>> sets;
  for (int32_t n : all) sets.push_back({n});
  if (all.size() >= 2) sets.push_back(all);
  if (settings_.repair_chain) {  // e's free nodes and the free chain neighbours of its curve nodes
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

bool Smoother::RepairWith(int32_t e, const std::vector<int32_t>& s_nodes) {
  RepairStarts candidates;
  if (!PassingStarts(e, s_nodes, candidates)) return false;
  for (const auto& [f, x] : candidates) {
    if (RepairFrom(e, s_nodes, x)) return true;
  }
  return false;
}

bool Smoother::PassingStarts(int32_t e, const std::vector<int32_t>& s_nodes,
                             RepairStarts& candidates) {
  const int dims = BuildSpaces(s_nodes);
  if (dims < 0) return false;
  PrepareUnion(s_nodes);
  const std::vector<Vec3> saved = PositionsOf(s_nodes);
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
  double f_best = kBarrier;
  SampleRepairGrid(e, s_nodes, own, slo, shi, placed, saved, f_best, candidates);
  if (f_best >= kBarrier && settings_.repair_own_evaluations > 0) {
    DescendOwnBadness(e, s_nodes, own, lo, hi, placed, saved, f_best, candidates);
  }
  return true;
}

// Step (1) of a repair move: the grid over the sampled box [slo, shi] of S (spaces_ and union_
// built for S, union element `own` = e). f_best: the least soft objective where e passes alone;
// candidates: the best settings_.repair_candidates distinct such points, in order. mesh_.xyz
// of S is put back to `saved`.
void Smoother::SampleRepairGrid(int32_t e, const std::vector<int32_t>& s_nodes, size_t own,
                                const std::vector<double>& slo, const std::vector<double>& shi,
                                std::vector<Placed>& placed, const std::vector<Vec3>& saved,
                                double& f_best, RepairStarts& candidates) {
  const int dims = static_cast<int>(slo.size());
  const int max_candidates = std::max(1, settings_.repair_candidates);
  const int per_axis = std::max(
      2, std::min(settings_.repair_samples_per_axis,
                  static_cast<int>(std::floor(
                      std::pow(std::max(settings_.repair_samples, 1), 1.0 / dims) + 1e-9))));
  std::vector<int> idx(dims, 0);
  std::vector<double> x(dims);
  // Distinct starts: a point within 1.5 grid steps (in every parameter) of a better kept one
  // is skipped, and replaces the worse kept ones it is that close to.
  auto near = [&](const std::vector<double>& c) {
    for (int k = 0; k < dims; ++k) {
      if (std::abs(c[k] - x[k]) > 1.5 * (shi[k] - slo[k]) / per_axis) return false;
    }
    return true;
  };
  while (true) {
    for (int k = 0; k < dims; ++k) x[k] = slo[k] + (shi[k] - slo[k]) * (idx[k] + 0.5) / per_axis;
    if (SetJoint(s_nodes, x.data(), placed) && PassesAlone(own)) {
      const double f = EvaluateUnionSoft(e);
      if (f < f_best) f_best = f;
      // The best settings_.repair_candidates points, in order.
      bool skip = false;
      for (const auto& c : candidates) skip = skip || (c.first <= f && near(c.second));
      if (!skip) {
        std::erase_if(candidates, [&](const auto& c) { return near(c.second); });
      }
      if (!skip &&
          (static_cast<int>(candidates.size()) < max_candidates || f < candidates.back().first)) {
        if (static_cast<int>(candidates.size()) == max_candidates) candidates.pop_back();
        auto at = std::upper_bound(
            candidates.begin(), candidates.end(), f,
            [](double v, const std::pair<double, std::vector<double>>& c) { return v < c.first; });
        candidates.insert(at, {f, x});
      }
    }
    Restore(s_nodes, saved);
    int k = 0;
    while (k < dims && ++idx[k] == per_axis) idx[k++] = 0;
    if (k == dims) break;
  }
}

// Step (1) when no grid point makes e pass: a descent (settings_.joint_method,
// repair_own_evaluations) of e's own badness over the box [lo, hi] of S from the current
// position, e's validity and held constraints a barrier. An end point where e passes alone is
// the one candidate (f_best its soft objective). mesh_.xyz of S is put back to `saved`.
void Smoother::DescendOwnBadness(int32_t e, const std::vector<int32_t>& s_nodes, size_t own,
                                 const std::vector<double>& lo, const std::vector<double>& hi,
                                 std::vector<Placed>& placed, const std::vector<Vec3>& saved,
                                 double& f_best, RepairStarts& candidates) {
  const int dims = static_cast<int>(lo.size());
  double h = 0.0;
  for (const NodeSpace& sp : spaces_) h = std::max(h, sp.h);
  auto own_badness = [&](std::span<const double> x) {
    ++evaluations_;
    double f = kBarrier;
    if (SetJoint(s_nodes, x.data(), placed) && OwnValid(own)) {
      const int nc = Corners(mesh_.element_nodes[e]);
      const std::array<Vec3, 4> c = CornersOf(e);
      f = TargetOf(quality::Corners(c.data(), nc), normals_[e], nc).badness;
    }
    Restore(s_nodes, saved);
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
    candidates.push_back({f_best, res->x});
  }
  Restore(s_nodes, saved);
}

// Steps (2) and (3) of a repair move from the position x of S, where e passes.
bool Smoother::RepairFrom(int32_t e, const std::vector<int32_t>& s_nodes,
                          std::vector<double> best) {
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
void Smoother::AddBlockers(int32_t e, std::vector<int32_t>& nodes) const {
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

int Smoother::ParameterCount(const std::vector<int32_t>& nodes) const {
  int total = 0;
  for (int32_t n : nodes) total += binding_.locations()[n].dim == EntityDim::kFace ? 2 : 1;
  return total;
}

}  // namespace shellsmooth::local_smoothing
