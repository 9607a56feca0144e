# Tests of core/param: synthetic faces built in code, then every face of the real cases.
add_library(shellsmooth_param_test_patches STATIC patch_brep.cc)
target_link_libraries(shellsmooth_param_test_patches
  PUBLIC shellsmooth_model PRIVATE shellsmooth_warnings)

shellsmooth_add_test(param_test parametrize_face_test.cc
  LIBS shellsmooth_param shellsmooth_param_test_patches)

shellsmooth_add_test(param_real_data_test param_real_data_test.cc
  LIBS shellsmooth_param shellsmooth_build shellsmooth_msh)

# Periodic faces of every topology (tori, seams split or touched by holes), built by gmsh's
# OpenCASCADE kernel in the test (periodic_faces.py), initialised and smoothed.
shellsmooth_add_test(param_periodic_faces_test periodic_faces_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
target_compile_definitions(param_periodic_faces_test PRIVATE
  SHELLSMOOTH_PARAM_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
