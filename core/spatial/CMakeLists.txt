# shellsmooth_spatial: spatial indexes and node location on the faceted geometry
# (curve segments, face facets in 3D, facets in uv; LocateMeshNodes).
shellsmooth_core_module(shellsmooth_spatial
  SOURCES curve_locator.cc face_locator.cc uv_locator.cc geometry_index.cc node_location.cc
  DEPS shellsmooth_model TBB::tbb)
