# shellsmooth_quality: element quality metrics, reference normals from the facets, the mesh quality
# report (docs/metrics.md §2, docs/report.md). oneTBB parallelises the per-element loops when
# available.
set(_quality_deps shellsmooth_model)
if(TARGET TBB::tbb)
  list(APPEND _quality_deps TBB::tbb)
endif()
shellsmooth_core_module(shellsmooth_quality
  SOURCES metrics.cc mesh_check.cc reference_normals.cc quality_report.cc
  DEPS ${_quality_deps})
if(TARGET TBB::tbb)
  target_compile_definitions(shellsmooth_quality PRIVATE SHELLSMOOTH_QUALITY_HAVE_TBB)
endif()
