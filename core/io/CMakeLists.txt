# File formats: shellsmooth_msh (Gmsh MSH 4.1 reader / writer, ASCII and binary),
# shellsmooth_formats (Nastran bulk data reader / writer, VTU writer) and shellsmooth_files (read /
# write a mesh or geometry file by its extension).
shellsmooth_core_module(shellsmooth_msh
  SOURCES msh_reader.cc msh_writer.cc
  DEPS shellsmooth_model shellsmooth_base)

shellsmooth_core_module(shellsmooth_formats
  SOURCES abaqus_writer.cc lsdyna_writer.cc mesh_write_check.cc nastran_reader.cc
    nastran_writer.cc vtu_writer.cc
  DEPS shellsmooth_model shellsmooth_base shellsmooth_deck absl::flat_hash_set)

shellsmooth_core_module(shellsmooth_files
  SOURCES mesh_files.cc
  DEPS shellsmooth_msh shellsmooth_formats shellsmooth_deck shellsmooth_build
    shellsmooth_quality)

if(SHELLSMOOTH_FUZZ)
  # Coverage instrumentation for libFuzzer (tests/io_msh/msh_fuzz.cc and
  # tests/io_formats/nastran_fuzz.cc link -fsanitize=fuzzer).
  target_compile_options(shellsmooth_msh PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_options(shellsmooth_formats PRIVATE -fsanitize=fuzzer-no-link)
endif()
