// Tangent-constrained Laplacian smoothing of mesh nodes on geometry edges (paper §4.1,
// Eqs. 1–8; docs/algorithms.md §0 item 1 and §3; §6.1 step 1 of the driver).
//
// For every free node i on a geometry-edge chain, with x_i0 its position at the start of the
// call (one outer iteration of Algorithm 1) and t_i = unit(x_next − x_prev) its tangent (chord
// of the chain neighbours, paper Fig. 3a), the node moves along its tangent line only:
//
//     x_i = x_i0 + s_i t_i,
//     e_i = Σ_j (α_ij/2)|x_j − x_i|² + (β_i/2)|x_i − x_i0|²          (paper Eq. 1)
//
// with the stationarity condition (Σ_j α_ij + β_i) x_i − Σ_j α_ij x_j + λ·N = β_i x_i0
// (Eq. 8 with β counted once, docs/algorithms.md §0 item 1). Two schemes:
//  * local Gauss–Seidel: s_i = t_i·Σ_j α_ij (x_j − x_i0) / (Σ_j α_ij + β_i), node by node with
//    the neighbours' latest positions (closed form of the 5×5 system, docs/algorithms.md §3.2);
//  * global system: the constraints eliminated by the null space Z = blockdiag(t_i), one unknown
//    s_i per free node over all chains at once, (ZᵀAZ) s = Zᵀ(r − A x0) (docs/algorithms.md §3.3):
//      diagonal Σ_j α_ij + β_i, off-diagonal (i, j both free) −α_ij t_i·t_j,
//      rhs t_i·Σ_j α_ij (x_j0 − x_i0).
//    Sparse, symmetric when the neighbour graph is, positive definite for β > 0 (so closed loops
//    without a fixed node are solvable). Solved by a direct solver below
//    `direct_solver_max_nonzeros` (SuperLU as in the paper, or Eigen's simplicial LDLᵀ), by
//    Jacobi-preconditioned CG (symmetric) or BiCGSTAB (otherwise) above. When the free set is
//    unchanged from the previous call, the sparsity pattern and value-slot map are reused and
//    only values are refilled; SuperLU then keeps its column ordering and elimination tree
//    (Fact = SamePattern), LDLᵀ its ordering and symbolic factorisation. Converged
//    Gauss–Seidel equals the global solution (Gauss–Seidel on the same system). SuperLU
//    spends most of a call allocating its workspace, LDLᵀ with reuse far less
//    (docs/benchmarks.md "Edge-stage solver").
//
// Weights: α_ij = 1/|x_j0 − x_i0|² from the *initial* positions given at construction (the paper's
// choice, docs/algorithms.md §3.5) or α_ij = 1; β_i = beta·Σ_j α_ij (relative, so the result does
// not change when the model is scaled). NOTE: along a chain with chain-only neighbours the
// inverse-square weights pull a node towards its nearer neighbour (the 1D fixed point has edge
// lengths ∝ ℓ_initial²), so they do not equalise spacing; α = 1 does. See the tests.
//
// Fixed nodes (recomputed at every call from the current positions, docs/algorithms.md §3.4): ends
// of open chains, nodes the caller locks, nodes that occur more than once in the chains (on more
// than one curve), nodes of inactive chains, nodes whose tangent is undefined (a chain neighbour
// coincides with the node, or prev and next coincide), and nodes whose angle prev–node–next θ_i is
// below θ_max (180° = straight). Non-finite positions are an error.
//
// Valid in, valid out (docs/algorithms.md §3.3, §6.3): a move is refused or shortened when it would
// make an element edge shorter than `min_edge_length` or when the caller's validity callback
// rejects it. The local scheme halves the step (towards the node's current position) per move; the
// global scheme applies the solution, then backtracks failing nodes towards x_i0 by halving (and,
// if a node fails even at x_i0, the moving free nodes of its 2-ring of element edges), so both
// schemes end in a state in which every checked node passed its check after its last change.
//
// The smoother is not a projection: moved nodes leave the curve (they stay on tangent lines);
// the driver projects them back onto the polylines (docs/algorithms.md §3.6) between calls.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/types.h"

namespace shellsmooth {

// Mesh nodes along one geometry curve, in order. For an open chain the first and last nodes are
// the vertex nodes (always fixed). A closed chain lists every node once; a repeated first node
// at the end (the B-rep polyline convention) is accepted and dropped.
struct EdgeChain {
  std::vector<int32_t> nodes;  // indices into the global node arrays (#nodes_c)
  bool closed = false;         // true: nodes.back() is joined to nodes.front()
};

// Element-edge neighbour lists of every mesh node in CSR form. Neighbours of node i are
// indices[offsets[i] .. offsets[i+1]). Each neighbour listed once, no self loops. May be empty
// (both spans) when EdgeSmoothOptions::neighbours is kChainOnly; then the min-edge-length check
// uses the chain neighbours only.
struct NodeAdjacency {
  std::span<const int32_t> offsets;  // #N+1, non-decreasing, offsets[0] = 0
  std::span<const int32_t> indices;  // #offsets[N], each in [0, N)
};

enum class EdgeSmoothScheme : int8_t {
  kLocalGaussSeidel,  // closed form per node, neighbours' latest positions (algorithms.md §3.2)
  kGlobalSystem,      // one sparse n×n null-space system over all chains (algorithms.md §3.3)
};

enum class EdgeNeighbours : int8_t {
  kAllElementEdges,  // N(i) = all nodes joined to i by element edges (face nodes act as fixed)
  kChainOnly,        // N(i) = the chain prev/next only: pure 1D spacing smoothing
};

enum class EdgeWeights : int8_t {
  kInverseInitialLengthSquared,  // α_ij = 1/|x_j − x_i|² at the construction positions (paper)
  kUniform,                      // α_ij = 1
  // α_ij = min(1, c² h_i h_j / |x_j − x_i|²) at the construction positions, h_i = mean length of
  // node i's chain edges (h_j = h_i for a face node j), c = EdgeSmoothOptions::
  // capped_length_ratio: α = 1 for the neighbours of an ordinary element layer, the paper's
  // 1/ℓ² fall-off (relative to the local spacing) for edges much longer than the spacing along
  // the curve — a sliver or fan triangle spanning many chain nodes. With α = 1 such an edge pulls
  // every chain node it touches toward one far node (see GlobalSmoothOptions::edge_weights).
  kCappedInverseSquare,
};

enum class EdgeDirectSolver : int8_t {
  kSuperLu,         // SuperLU LU (symmetric mode for a symmetric graph), ordering reused
  kSimplicialLdlt,  // Eigen SimplicialLDLT (AMD ordering + symbolic factorisation reused)
};

// Validity check supplied by the driver. Must return whether every element incident to `node`
// is acceptable (e.g. not inverted in uv or 3D) with `node` at `candidate` and every other node
// at `xyz` (the smoother's current working positions of all #N nodes; xyz[node] is the node's
// previous position or already the candidate). Called many times: keep it cheap, no side
// effects. Must be deterministic.
using EdgeMoveValidity =
    std::function<bool(int32_t node, const Vec3& candidate, std::span<const Vec3> xyz)>;

struct EdgeSmoothOptions {
  // Local Gauss–Seidel (closed form per node) or the global sparse system.
  EdgeSmoothScheme scheme = EdgeSmoothScheme::kGlobalSystem;
  // Relative regularisation: β_i = beta · Σ_j α_ij (paper Eq. 1, "e.g. 0.0005"); >= 0.
  double beta = 0.0005;
  // Nodes whose angle prev–node–next is below this are fixed (degrees, paper: 80).
  double theta_max_deg = 80.0;
  // Which neighbours enter the Laplacian.
  EdgeNeighbours neighbours = EdgeNeighbours::kAllElementEdges;
  // α weights.
  EdgeWeights weights = EdgeWeights::kInverseInitialLengthSquared;
  // kCappedInverseSquare: neighbours up to this × the local chain spacing away get α = 1.
  double capped_length_ratio = 1.4142135623730951;  // √2
  // Anticipated following γ ∈ [0, 1) of the neighbours that are on no chain (face nodes): the
  // driver's next face stage moves them along with the edge nodes, which makes the plain outer
  // iteration (edge stage with face nodes held, then face stage with edge nodes held) a block
  // Gauss–Seidel that converges slowly on long curves (every curve mode is damped by the face nodes
  // "holding" it; docs/benchmarks.md "Edge face-follow"). With γ the Laplacian term of such a
  // neighbour j becomes α (x_j0 + γ (x_i − x_i0) − x_i): its diagonal weight is (1 − γ)α while the
  // right-hand side t·α(x_j0 − x_i0) is unchanged, so the outer fixed point (no node moves: Σ_j
  // α_ij t_i·(x_j − x_i) = 0) is exactly that of γ = 0 — only the speed of reaching it changes. β_i
  // keeps using the full Σ_j α_ij.
  double face_follow = 0.0;
  // Local scheme: Gauss–Seidel sweeps per call (x_i0 and t_i stay those of the call start).
  int gauss_seidel_sweeps = 1;
  // Local scheme: over-relaxation ω ∈ (0, 2) of each Gauss–Seidel move, x ← x + ω (x_gs − x)
  // (SOR; the fixed point is unchanged).
  double gauss_seidel_relaxation = 1.0;
  // Local scheme: stop sweeping early when no node moved more than this × its shortest
  // neighbour distance in a sweep (0 = always run gauss_seidel_sweeps).
  double gauss_seidel_rel_tolerance = 0.0;
  // Refuse moves that make an element edge shorter than this (model units; 0 = off). A move
  // that lengthens an already short edge is allowed.
  double min_edge_length = 0.0;
  // Optional validity check (see EdgeMoveValidity); empty = every move is valid.
  EdgeMoveValidity validity;
  // Step halvings tried before a move is refused (local) / a node is put back (global).
  int max_step_halvings = 8;
  // Global scheme: a direct solver when the matrix has fewer non-zeros than this, else
  // iterative (paper §4.6.1: SuperLU below 10⁶ entries).
  int64_t direct_solver_max_nonzeros = 1'000'000;
  // Global scheme, direct solver: SuperLU (paper), or Eigen's simplicial LDLᵀ (symmetric
  // neighbour graph only, else SuperLU), whose symbolic analysis is kept per pattern.
  EdgeDirectSolver direct_solver = EdgeDirectSolver::kSuperLu;
  // Global scheme, iterative solver: relative residual tolerance and iteration cap.
  double iterative_tolerance = 1e-12;
  int iterative_max_iterations = 2000;
};

enum class EdgeLinearSolver : int8_t {
  kNone,               // local scheme, or no free node
  kSuperLu,            // direct sparse LU (SuperLU via Eigen)
  kSimplicialLdlt,     // direct sparse LDLᵀ (Eigen)
  kConjugateGradient,  // Jacobi-preconditioned CG (symmetric matrix)
  kBiCgStab,           // Jacobi-preconditioned BiCGSTAB (non-symmetric neighbour graph)
};

// Counts and solver facts of one Smooth() call.
struct EdgeSmoothStats {
  int32_t free_nodes = 0;
  int32_t fixed_end = 0;            // ends of open chains
  int32_t fixed_caller = 0;         // locked by the caller, on several chains, or chain inactive
  int32_t fixed_tangent = 0;        // tangent undefined (coincident chain neighbours)
  int32_t fixed_angle = 0;          // θ_i < θ_max
  int32_t shortened_moves = 0;      // moves accepted only after step halving
  int32_t refused_moves = 0;        // moves refused entirely (node kept its previous position)
  int32_t unresolved_nodes = 0;     // global: checks still failing with the node and its 2-ring
                                    // at their previous positions (the input was already invalid)
  int32_t gauss_seidel_sweeps = 0;  // sweeps run (local scheme)
  EdgeLinearSolver solver = EdgeLinearSolver::kNone;
  int64_t nonzeros = 0;           // of the global matrix
  bool pattern_reused = false;    // the previous call's sparsity pattern and value-slot map
                                  // were reused, and with them SuperLU's column ordering +
                                  // elimination tree or LDLᵀ's ordering + symbolic factors
  int32_t solver_iterations = 0;  // iterative solver
  double solver_residual = 0.0;   // relative residual |b − M s| / |b| of the global solve
  // Wall times of the call's phases (seconds): fixed flags + tangents + assembly, the sparse
  // factorisation and solve (global) or the sweeps (local, checks included), the global
  // scheme's backtracking checks.
  double t_setup_s = 0.0;
  double t_solve_s = 0.0;
  double t_checks_s = 0.0;
};

// Result for one chain, in the chain's node order (closed chains without the repeated node).
struct EdgeChainResult {
  std::vector<Vec3> xyz;       // #nodes_c new positions, model units (fixed nodes unchanged)
  std::vector<uint8_t> fixed;  // #nodes_c, 1 = fixed in this call
  double max_move = 0.0;       // largest |x_new − x_0| over the chain, model units
  // Largest |x_new − x_0| / h_i over the chain, h_i = mean length of node i's element edges
  // (chain edges without adjacency) at x_0: the "fraction of the local element size" of the
  // convergence test (docs/algorithms.md §6.2, default 4 %).
  double max_move_rel = 0.0;
};

struct EdgeSmoothResult {
  std::vector<EdgeChainResult> chains;  // one per chain, in input order
  EdgeSmoothStats stats;
};

// Stateful smoother for one mesh: topology, α and the solver's symbolic data survive between
// outer iterations (call Smooth() once per iteration with the current positions). Not
// thread-safe: Smooth() updates the solver cache.
class EdgeSmoother {
 public:
  // chains: the geometry-edge chains; adjacency: element-edge neighbours of all #N nodes (may
  // be empty for kChainOnly); initial_xyz: #N positions (model units) that define α; locked:
  // #N flags (non-zero = never move) or empty. Errors (InvalidArgument) name the chain/node at
  // fault: node index out of range, chain with fewer than 2 nodes, malformed CSR, consecutive
  // chain nodes not joined by an element edge (kAllElementEdges), coincident or non-finite
  // initial positions of a node and a neighbour, bad option values.
  static absl::StatusOr<EdgeSmoother> Create(std::vector<EdgeChain> chains, NodeAdjacency adjacency,
                                             int32_t num_nodes, std::span<const Vec3> initial_xyz,
                                             std::span<const uint8_t> locked,
                                             EdgeSmoothOptions options);

  EdgeSmoother(EdgeSmoother&&) noexcept;
  EdgeSmoother& operator=(EdgeSmoother&&) noexcept;
  ~EdgeSmoother();

  // One smoothing pass. xyz: #N current positions (they become x_i0). active_chains: #chains
  // flags (non-zero = smooth this chain) or empty = all; nodes of inactive chains are fixed.
  // Errors: InvalidArgument for wrong sizes or non-finite positions of chain nodes or their
  // neighbours; Internal if the sparse factorisation fails (singular system, only with β = 0).
  absl::StatusOr<EdgeSmoothResult> Smooth(std::span<const Vec3> xyz,
                                          std::span<const uint8_t> active_chains = {});

  const EdgeSmoothOptions& options() const { return options_; }
  // The chains as used (closed chains without a repeated end node).
  const std::vector<EdgeChain>& chains() const { return chains_; }

 private:
  struct SolverCache;   // pimpl around the sparse back ends (SuperLU is not movable)
  struct Pass;          // the state of one Smooth() call (edge_smoother_pass.h)
  struct Backtracking;  // the global scheme's step halving (edge_backtracking.cc)

  EdgeSmoother();

  // Setup (edge_smoother.cc): the slots of chain c and their Laplacian neighbours with α.
  absl::Status AddChainSlots(size_t c, std::span<const Vec3> initial_xyz,
                             std::span<const uint8_t> locked,
                             const std::vector<int32_t>& occurrences,
                             const std::vector<double>& chain_spacing);
  bool Adjacent(int32_t a, int32_t b) const;
  // Fixed flags and tangents of one call from the current positions (edge_smoother.cc).
  absl::Status PrepareSlots(Pass& pass, std::span<const uint8_t> active_chains) const;
  // The chain results of one call (edge_smoother.cc).
  void CollectResult(const Pass& pass, EdgeSmoothResult& result) const;
  // Element-edge neighbours used by the checks: the adjacency if given, else the chain.
  template <typename F>
  void ForEachCheckNeighbour(size_t slot, F&& fn) const;
  // Is `candidate` acceptable for the node of `slot`, with the other nodes at pass.work? `ref`
  // gives the state the move starts from (for "does this shorten the edge";
  // edge_backtracking.cc).
  bool Acceptable(const Pass& pass, size_t slot, const Vec3& candidate,
                  std::span<const Vec3> ref) const;
  // The local scheme (edge_gauss_seidel.cc).
  void GaussSeidel(Pass& pass) const;
  // The global scheme: assembly and solve (edge_global_system.cc), then Backtrack.
  absl::Status SolveGlobal(Pass& pass);
  void AssemblePattern(const Pass& pass);
  void FillValues(Pass& pass);
  absl::Status SolveSystem(Pass& pass);
  // Applies the global solution, then backtracks failing nodes towards x_i0
  // (edge_backtracking.cc).
  void Backtrack(Pass& pass) const;

  int32_t num_nodes_ = 0;
  EdgeSmoothOptions options_;
  std::vector<EdgeChain> chains_;
  // Per chain node slot (chains concatenated): its mesh node, chain prev/next node (-1 none).
  std::vector<int32_t> slot_node_;
  std::vector<int32_t> slot_prev_;
  std::vector<int32_t> slot_next_;
  std::vector<int32_t> chain_offset_;  // #chains+1 slot offsets
  // Static fixed reason per slot: 0 none, 1 chain end, 2 caller/shared.
  std::vector<uint8_t> slot_static_fixed_;
  // Laplacian neighbours of each slot (CSR over slots) with α.
  std::vector<int32_t> nbr_offset_;
  std::vector<int32_t> nbr_node_;
  std::vector<double> nbr_alpha_;
  std::vector<double> nbr_diag_;  // α, or (1 − face_follow)·α for a neighbour on no chain
  // Element-edge adjacency (copied), empty when not given.
  std::vector<int32_t> adj_offset_;
  std::vector<int32_t> adj_index_;
  bool laplacian_symmetric_ = true;
  std::unique_ptr<SolverCache> cache_;
};

// Mean length at `xyz` of the chain edges at every node (over all chains the node is on; an
// open chain's end has one), model units; 0 for nodes on no chain. The h_i of
// kCappedInverseSquare, and the driver's local element size of a curve node.
std::vector<double> MeanChainEdgeLengths(std::span<const EdgeChain> chains,
                                         std::span<const Vec3> xyz);

// One-shot convenience: Create() + Smooth(xyz) with initial_xyz = xyz, no locked nodes.
absl::StatusOr<EdgeSmoothResult> SmoothEdgeChains(std::span<const EdgeChain> chains,
                                                  NodeAdjacency adjacency,
                                                  std::span<const Vec3> xyz,
                                                  const EdgeSmoothOptions& options);

}  // namespace shellsmooth
