# Tests of core/quality (metrics, reference normals, report) and its benchmark program.
shellsmooth_add_test(quality_metrics_test metrics_test.cc LIBS shellsmooth_quality)
shellsmooth_add_test(quality_reference_normals_test reference_normals_test.cc
                     LIBS shellsmooth_quality)
shellsmooth_add_test(quality_report_test quality_report_test.cc LIBS shellsmooth_quality)

# Benchmark (not a test): bin/quality_bench prints timings of EvaluateMesh on synthetic meshes.
add_executable(quality_bench quality_bench.cc)
target_link_libraries(quality_bench PRIVATE shellsmooth_quality shellsmooth_warnings)

# Real cases (needs the MSH reader and the B-rep / mesh builders of core/io and core/brep).
shellsmooth_add_test(quality_real_data_test real_data_test.cc
                     LIBS shellsmooth_quality shellsmooth_msh shellsmooth_build)
target_compile_definitions(quality_bench PRIVATE QUALITY_BENCH_REAL_DATA)
target_link_libraries(quality_bench PRIVATE shellsmooth_msh shellsmooth_build
                      shellsmooth_test_support)
# Extreme floors (quality_floors.h).
shellsmooth_add_test(quality_floors_test quality_floors_test.cc LIBS shellsmooth_quality)
# Quality criteria sets (criteria.h): penalties, quality index, validation, presets.
shellsmooth_add_test(quality_criteria_test criteria_test.cc LIBS shellsmooth_quality)
