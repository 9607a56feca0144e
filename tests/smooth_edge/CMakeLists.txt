# Edge stage: tangent-constrained Laplacian (both schemes) and the Hermite lift.
shellsmooth_add_test(smooth_edge_test
  edge_smoother_test.cc hermite_lift_test.cc
  LIBS shellsmooth_edge_smoother)

# Timing program (not a ctest): ~22k chain nodes, both schemes.
add_executable(edge_bench edge_bench.cc)
target_link_libraries(edge_bench PRIVATE shellsmooth_edge_smoother shellsmooth_warnings)
