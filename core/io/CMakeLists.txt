# File formats. Each format family keeps its own list (owned separately):
#   msh.cmake     -> shellsmooth_msh      (Gmsh MSH 4.1 reader / writer)
#   formats.cmake -> shellsmooth_formats  (Nastran bulk data, VTU)
#   files.cmake   -> shellsmooth_files    (read / write a mesh file by extension)
include(${CMAKE_CURRENT_SOURCE_DIR}/msh.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/formats.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/files.cmake OPTIONAL)
