# shellsmooth_formats: Nastran bulk data reader / writer and the VTU writer.
shellsmooth_core_module(shellsmooth_formats
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/nastran_reader.cc
    ${CMAKE_CURRENT_LIST_DIR}/nastran_writer.cc
    ${CMAKE_CURRENT_LIST_DIR}/vtu_writer.cc
  DEPS shellsmooth_model shellsmooth_base absl::flat_hash_set)
if(SHELLSMOOTH_FUZZ)
  # Coverage instrumentation for libFuzzer (tests/io_formats/nastran_fuzz.cc).
  target_compile_options(shellsmooth_formats PRIVATE -fsanitize=fuzzer-no-link)
endif()
