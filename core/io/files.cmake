# shellsmooth_files: read / write a mesh or geometry file by its extension.
shellsmooth_core_module(shellsmooth_files
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mesh_files.cc
  DEPS shellsmooth_msh shellsmooth_formats shellsmooth_build shellsmooth_quality)
