# Tests of core/spatial (curve / face / uv locators, GeometryIndex, LocateMeshNodes).
shellsmooth_add_test(spatial_test
  curve_locator_test.cc face_locator_test.cc uv_locator_test.cc node_location_test.cc
  LIBS shellsmooth_spatial)

# Real data: needs the MSH reader and the model builder (other modules).
shellsmooth_add_test(spatial_real_data_test real_data_test.cc
  LIBS shellsmooth_spatial shellsmooth_build shellsmooth_msh)

# Benchmark program (not a test): build-*/bin/spatial_benchmark [CASE_DIR].
find_package(Boost 1.74 QUIET)
if(Boost_FOUND)
  add_executable(spatial_benchmark spatial_benchmark.cc)
  target_link_libraries(spatial_benchmark PRIVATE shellsmooth_spatial shellsmooth_build
    shellsmooth_msh shellsmooth_test_support shellsmooth_warnings Boost::headers TBB::tbb)
  # Boost 1.74's geometry headers include a deprecated Boost header (a #pragma message).
  target_compile_definitions(spatial_benchmark PRIVATE BOOST_ALLOW_DEPRECATED_HEADERS)
endif()
