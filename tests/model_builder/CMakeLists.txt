# Tests of shellsmooth_build: BuildBrep, BuildShellMesh, CheckMeshAgainstBrep, ShellMeshToMsh.
shellsmooth_add_test(build_brep_builder_test brep_builder_test.cc LIBS shellsmooth_build)
shellsmooth_add_test(build_mesh_builder_test mesh_builder_test.cc LIBS shellsmooth_build)

# Real cases (tests/data) need the MSH reader / writer.
shellsmooth_add_test(build_real_data_test real_data_test.cc
                     LIBS shellsmooth_build shellsmooth_msh protobuf::libprotobuf)
shellsmooth_add_test(build_robustness_test robustness_test.cc LIBS shellsmooth_build)

# Feature curves (core/brep/feature_curves.h): folded squares built in code, and the casting.
shellsmooth_add_test(build_feature_curves_test feature_curves_test.cc LIBS shellsmooth_files)
