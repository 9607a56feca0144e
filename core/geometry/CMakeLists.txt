# shellsmooth_geometry: a B-rep initialised for smoothing (indexes + parametrisations) and a
# mesh bound to it (node locations, uv, face patches) and the move limit measured on it.
shellsmooth_core_module(shellsmooth_geometry
  SOURCES prepared_geometry.cc mesh_binding.cc classify_by_projection.cc move_limit.cc
  DEPS shellsmooth_param shellsmooth_spatial TBB::tbb)
