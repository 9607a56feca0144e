# shellsmooth_model: the data model (topology, B-rep, shell mesh).
shellsmooth_core_module(shellsmooth_model
  SOURCES topology.cc brep.cc ${CMAKE_CURRENT_SOURCE_DIR}/../mesh/shell_mesh.cc)

# build.cmake -> shellsmooth_build: Brep and ShellMesh from an MSH document (and back).
include(${CMAKE_CURRENT_SOURCE_DIR}/build.cmake OPTIONAL)
