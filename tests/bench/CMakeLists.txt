# shellsmooth-bench [DATA_DIR]: Table 2 timings and quality of global smoothing on every case.
add_executable(shellsmooth-bench shellsmooth_bench.cc)
target_link_libraries(shellsmooth-bench PRIVATE shellsmooth_pipeline shellsmooth_files
  shellsmooth_test_support shellsmooth_warnings)
set_target_properties(shellsmooth-bench PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
