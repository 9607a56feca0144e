# shellsmooth_model: the data model (topology, B-rep, shell mesh).
shellsmooth_core_module(shellsmooth_model
  SOURCES topology.cc brep.cc feature_curves.cc ${CMAKE_CURRENT_SOURCE_DIR}/../mesh/shell_mesh.cc)

# shellsmooth_build: faceted B-rep and shell mesh built from MSH documents, and the way back
# (brep_builder.h, ../mesh/mesh_builder.h).
shellsmooth_core_module(shellsmooth_build
  SOURCES brep_builder.cc ${CMAKE_CURRENT_SOURCE_DIR}/../mesh/mesh_builder.cc
  DEPS shellsmooth_model)
