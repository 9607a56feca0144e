# Gmsh MSH 4.1 reader / writer tests (core/io/msh_*).
shellsmooth_add_test(io_msh_test msh_reader_test.cc msh_writer_test.cc msh_gmsh_peer_test.cc
  LIBS shellsmooth_msh)
target_compile_definitions(io_msh_test PRIVATE
  SHELLSMOOTH_MSH_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# Timing of the reader / writer on the large case (not a ctest).
add_executable(msh_bench msh_bench.cc)
target_link_libraries(msh_bench PRIVATE shellsmooth_msh shellsmooth_test_support
                      shellsmooth_warnings)

# libFuzzer target (clang, -DSHELLSMOOTH_FUZZ=ON); ctest label "fuzz" runs it for 20 s.
if(SHELLSMOOTH_FUZZ)
  add_executable(msh_fuzz msh_fuzz.cc)
  target_compile_options(msh_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(msh_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(msh_fuzz PRIVATE shellsmooth_msh shellsmooth_warnings)
  set(msh_fuzz_corpus ${CMAKE_CURRENT_BINARY_DIR}/msh_fuzz_corpus)
  file(MAKE_DIRECTORY ${msh_fuzz_corpus})
  add_test(NAME msh_fuzz
           COMMAND msh_fuzz -max_total_time=20 -rss_limit_mb=2048 ${msh_fuzz_corpus}
                   ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds
                   ${PROJECT_SOURCE_DIR}/tests/data/smoke_bent_strip)
  set_tests_properties(msh_fuzz PROPERTIES LABELS fuzz TIMEOUT 120)
endif()
