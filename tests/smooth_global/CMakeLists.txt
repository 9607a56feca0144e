# Global smoothing driver (Algorithm 1) on the real cases, both schemes.
shellsmooth_add_test(global_smoothing_test global_smoothing_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
# Analytic driver tests on meshes and B-reps built in code.
shellsmooth_add_test(global_smoothing_analytic_test analytic_test.cc
  LIBS shellsmooth_pipeline shellsmooth_build)
# The large case (casting_ribs_large) takes longer than the default budget.
shellsmooth_add_test(global_smoothing_slow_test global_smoothing_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files LABELS slow)
target_compile_definitions(global_smoothing_slow_test PRIVATE SHELLSMOOTH_SLOW_CASES)
# A graded plate with a hole built by gmsh (graded_plate.py) through both size fields.
shellsmooth_add_test(global_graded_plate_test graded_plate_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
target_compile_definitions(global_graded_plate_test PRIVATE
  SHELLSMOOTH_GLOBAL_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
