shellsmooth_add_test(optimiser_test optimiser_test.cc LIBS shellsmooth_optimise)
shellsmooth_add_test(local_smoother_test local_smoother_test.cc
  LIBS shellsmooth_optimise shellsmooth_failure_classes shellsmooth_files)
shellsmooth_add_test(locked_failures_test locked_failures_test.cc
  LIBS shellsmooth_optimise shellsmooth_failure_classes shellsmooth_files)
shellsmooth_add_test(local_smoother_large_test local_smoother_large_test.cc
  LIBS shellsmooth_optimise shellsmooth_failure_classes shellsmooth_files LABELS slow)

# Optimiser comparison on the bundled cases (not a ctest).
add_executable(local_bench local_bench.cc)
target_link_libraries(local_bench PRIVATE shellsmooth_optimise shellsmooth_failure_classes
                      shellsmooth_files
                      shellsmooth_test_support shellsmooth_warnings)

# After global smoothing (SmoothMesh): the local stage's
# acceptance tests and the same benchmark (not a ctest).
shellsmooth_add_test(local_after_global_test local_after_global_test.cc
  LIBS shellsmooth_optimise shellsmooth_failure_classes shellsmooth_pipeline shellsmooth_files)
shellsmooth_add_test(failure_classes_test failure_classes_test.cc
  LIBS shellsmooth_optimise shellsmooth_failure_classes shellsmooth_files)
shellsmooth_add_test(local_after_global_large_test local_after_global_test.cc
  LIBS shellsmooth_optimise shellsmooth_failure_classes shellsmooth_pipeline shellsmooth_files
  LABELS slow)
target_compile_definitions(local_after_global_large_test PRIVATE SHELLSMOOTH_LARGE_CASE)
add_executable(local_after_global_bench local_after_global_bench.cc)
target_link_libraries(local_after_global_bench PRIVATE shellsmooth_optimise
                      shellsmooth_failure_classes shellsmooth_pipeline
                      shellsmooth_files shellsmooth_test_support shellsmooth_warnings)
# Extremes never worse: a move that would make the worst element worse is refused.
shellsmooth_add_test(local_extremes_test extremes_rule_test.cc
  LIBS shellsmooth_optimise shellsmooth_build)
