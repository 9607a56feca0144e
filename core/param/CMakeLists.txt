# shellsmooth_param: bijective parametrisation of faceted faces (Tutte / Floater mean-value map
# onto a convex polygon, seams cut, holes filled virtually) and uv <-> xyz helpers.
shellsmooth_core_module(shellsmooth_param
  SOURCES face_parametrization.cc boundary_polygon.cc sparse_solve.cc parametrize_face.cc
  DEPS shellsmooth_model superlu::superlu TBB::tbb)
