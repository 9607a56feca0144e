# shellsmooth_msh: Gmsh MSH 4.1 reader and writer (ASCII and binary).
shellsmooth_core_module(shellsmooth_msh
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/msh_reader.cc ${CMAKE_CURRENT_SOURCE_DIR}/msh_writer.cc
  DEPS shellsmooth_model shellsmooth_base)
if(SHELLSMOOTH_FUZZ)
  # Coverage instrumentation for libFuzzer (tests/io_msh/msh_fuzz.cc links -fsanitize=fuzzer).
  target_compile_options(shellsmooth_msh PRIVATE -fsanitize=fuzzer-no-link)
endif()
