# Knupp variational smoothing of one face's mesh patch in uv space (paper §4.4).
shellsmooth_core_module(shellsmooth_face_smoother
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/knupp_principles.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/knupp_stencil.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/face_setup.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/face_smoother.cc)
