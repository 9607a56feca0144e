# The wire schema passes `buf lint` (Buf's STANDARD rules).
add_test(NAME proto_buf_lint
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/buf_lint.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(proto_buf_lint PROPERTIES LABELS unit TIMEOUT 300 RESOURCE_LOCK build_tree_npm)

# Wire-to-model conversion: sizes checked against each other without 32-bit overflow.
shellsmooth_add_test(proto_convert_bounds_test convert_bounds_test.cc
  LIBS shellsmooth_proto_convert)

# SmoothOptions and the report on the wire: max_move maps both ways and is range checked.
shellsmooth_add_test(proto_convert_options_test convert_options_test.cc
  LIBS shellsmooth_proto_convert)

# Criteria files and QualityCriteria (criteria_convert.h): parsing, errors, presets, both ways.
shellsmooth_add_test(proto_convert_criteria_test convert_criteria_test.cc
  LIBS shellsmooth_proto_convert)

# libFuzzer target (clang, -DSHELLSMOOTH_FUZZ=ON): FromProto on arbitrary mesh documents and
# options, seeded with the smoke case as uploads carry it; ctest label "fuzz" runs it 60 s.
if(SHELLSMOOTH_FUZZ)
  add_executable(convert_fuzz convert_fuzz.cc)
  target_compile_options(convert_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(convert_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(convert_fuzz PRIVATE shellsmooth_proto_convert shellsmooth_warnings)
  set(convert_fuzz_corpus ${CMAKE_CURRENT_BINARY_DIR}/convert_fuzz_corpus)
  file(MAKE_DIRECTORY ${convert_fuzz_corpus})
  add_test(NAME convert_fuzz
           COMMAND convert_fuzz -max_total_time=60 -timeout=10 -rss_limit_mb=2048
                   -max_len=65536 ${convert_fuzz_corpus} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds)
  set_tests_properties(convert_fuzz PROPERTIES LABELS fuzz TIMEOUT 180)
endif()
