# shellsmooth_optimise: local optimisation smoothing (paper §5, Algorithms 2–3; docs/algorithms.md
# §4, §7): the stage's options, bounded Brent, Powell with exact feasible intervals, an NLopt
# wrapper for comparison, the local smoother driver and LockedFailures.
find_package(NLopt CONFIG REQUIRED)
shellsmooth_core_module(shellsmooth_optimise
  SOURCES local_options.cc brent.cc powell.cc search_polygon.cc nlopt_minimiser.cc
    locked_failures.cc local_smoother_state.cc local_objective.cc local_constraints.cc
    single_node_moves.cc joint_moves.cc repair_moves.cc failure_causes.cc local_smoother.cc
  DEPS shellsmooth_geometry shellsmooth_quality NLopt::nlopt TBB::tbb)
