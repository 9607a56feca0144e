shellsmooth_add_test(geometry_binding_test mesh_binding_test.cc
  LIBS shellsmooth_geometry shellsmooth_files)
# Classification of unclassified (Nastran) meshes by projection, on every case.
shellsmooth_add_test(geometry_classify_test classify_by_projection_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
