# Tests of core/io Nastran, LS-DYNA, Abaqus and VTU (target shellsmooth_formats).
shellsmooth_add_test(io_formats_test
  deck_mesh_writer_test.cc
  nastran_reader_test.cc
  nastran_bad_input_test.cc
  nastran_writer_test.cc
  vtu_writer_test.cc
  LIBS shellsmooth_formats shellsmooth_deck shellsmooth_files)

# libFuzzer target (clang, -DSHELLSMOOTH_FUZZ=ON): seeds are the good decks and the bad-input
# corpus; new inputs go to a corpus folder in the build tree. ctest label "fuzz" runs it 20 s.
if(SHELLSMOOTH_FUZZ)
  add_executable(nastran_fuzz nastran_fuzz.cc)
  target_compile_options(nastran_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(nastran_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(nastran_fuzz PRIVATE shellsmooth_formats shellsmooth_warnings)
  set(nastran_fuzz_corpus ${CMAKE_CURRENT_BINARY_DIR}/nastran_fuzz_corpus)
  file(MAKE_DIRECTORY ${nastran_fuzz_corpus})
  add_test(NAME nastran_fuzz
           COMMAND nastran_fuzz -max_total_time=20 -timeout=10 -rss_limit_mb=2048
                   -max_len=8192 ${nastran_fuzz_corpus}
                   ${CMAKE_CURRENT_SOURCE_DIR}/decks ${CMAKE_CURRENT_SOURCE_DIR}/bad_input)
  set_tests_properties(nastran_fuzz PROPERTIES LABELS fuzz TIMEOUT 120)
endif()
