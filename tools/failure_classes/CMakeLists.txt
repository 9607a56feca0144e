# shellsmooth_failure_classes: which elements the local stage leaves failing are out of reach of
# any allowed move (failure_classes.h). Used by local_failure_classify and the local-stage tests.
add_library(shellsmooth_failure_classes STATIC
  all_can_pass.cc classify_failures.cc strong_repair.cc)
target_include_directories(shellsmooth_failure_classes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_failure_classes
  PUBLIC shellsmooth_optimise shellsmooth_geometry shellsmooth_quality
  PRIVATE shellsmooth_warnings)

# Classification of the elements still failing after local smoothing on the bundled cases
# (a program, not a ctest; reads the cases through the test-data helpers).
add_executable(local_failure_classify local_failure_classify.cc)
target_link_libraries(local_failure_classify PRIVATE shellsmooth_failure_classes
                      shellsmooth_pipeline shellsmooth_files shellsmooth_test_support
                      shellsmooth_warnings)
