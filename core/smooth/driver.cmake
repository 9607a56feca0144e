# Global smoothing driver (paper §4, Algorithm 1; docs/algorithms.md §6) and the SmoothMesh entry
# point.
shellsmooth_core_module(shellsmooth_smoothing
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/global_smoother.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/global_stages.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/global_validity.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/global_repair.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/global_extrapolation.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/global_lift.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/smoothing.cc
  DEPS shellsmooth_geometry shellsmooth_face_smoother shellsmooth_edge_smoother
       shellsmooth_quality TBB::tbb)
# The local optimisation stage (paper §5, core/optimise, target shellsmooth_optimise) when it
# is in the tree; without it SmoothMesh answers UNIMPLEMENTED for stage local / both.
if(EXISTS ${PROJECT_SOURCE_DIR}/core/optimise/local_smoother.h AND
   EXISTS ${PROJECT_SOURCE_DIR}/core/optimise/local_smoother.cc)
  target_link_libraries(shellsmooth_smoothing PUBLIC shellsmooth_optimise)
  target_compile_definitions(shellsmooth_smoothing PRIVATE SHELLSMOOTH_HAVE_LOCAL_SMOOTHER=1)
endif()
