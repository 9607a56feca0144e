# shellsmooth_model: the data model (topology, B-rep, shell mesh).
shellsmooth_core_module(shellsmooth_model
  SOURCES topology.cc brep.cc ${CMAKE_CURRENT_SOURCE_DIR}/../mesh/shell_mesh.cc)
