# Edge stage (paper §4.1–4.2): tangent-constrained Laplacian smoothing of nodes on geometry
# edges (local Gauss–Seidel and global null-space system) and the cubic Hermite lift.
shellsmooth_core_module(shellsmooth_edge_smoother
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/edge_smoother.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/edge_gauss_seidel.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/edge_global_system.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/edge_backtracking.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/hermite_lift.cc
  DEPS superlu::superlu)
