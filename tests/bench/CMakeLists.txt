# Subdivided scale cases (shellsmooth-bench --subdivide K).
add_library(shellsmooth_bench_subdivision STATIC mesh_subdivision.cc)
target_link_libraries(shellsmooth_bench_subdivision
  PUBLIC shellsmooth_geometry PRIVATE shellsmooth_quality shellsmooth_warnings)

# shellsmooth-bench [DATA_DIR]: Table 2 timings and quality of global smoothing on every case;
# shellsmooth-bench --subdivide K CASE_DIR: the scale run of one case.
add_executable(shellsmooth-bench shellsmooth_bench.cc)
target_link_libraries(shellsmooth-bench PRIVATE shellsmooth_pipeline shellsmooth_files
  shellsmooth_bench_subdivision shellsmooth_test_support shellsmooth_warnings)
set_target_properties(shellsmooth-bench PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# side_by_side.py (shellsmooth against gmsh's smoothers) and server_throughput.py (the real
# server on 127.0.0.1) once on the smoke case: every column printed, every value sane.
if(TARGET shellsmooth AND TARGET shellsmooth-server)
  if(NOT TARGET shellsmooth_python_stubs)
    add_subdirectory(${PROJECT_SOURCE_DIR}/client/python ${CMAKE_BINARY_DIR}/client_python)
  endif()
  add_test(NAME bench_smoke
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke_test.py
                   ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(bench_smoke PROPERTIES TIMEOUT 60 LABELS "bench;smoke"
                       SKIP_RETURN_CODE 77)
endif()

# The subdivision of the scale cases, and one scale run (K = 1 on the smoke case) as a smoke.
shellsmooth_add_test(bench_subdivision_test mesh_subdivision_test.cc
  LIBS shellsmooth_bench_subdivision shellsmooth_pipeline shellsmooth_files)
add_test(NAME bench_subdivide_smoke
         COMMAND shellsmooth-bench --subdivide 1 ${PROJECT_SOURCE_DIR}/tests/data/smoke_bent_strip)
set_tests_properties(bench_subdivide_smoke PROPERTIES TIMEOUT 60 LABELS "bench;smoke"
                     PASS_REGULAR_EXPRESSION "x4 .* inverted 0 -> 0 \\|")
