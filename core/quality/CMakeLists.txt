# shellsmooth_quality: element quality metrics, metric bounds, reference normals from the facets,
# the mesh quality report (docs/metrics.md §2, docs/report.md); oneTBB runs the per-element loops.
shellsmooth_core_module(shellsmooth_quality
  SOURCES metrics.cc mesh_check.cc reference_normals.cc quality_report.cc quality_floors.cc
    criteria.cc
  DEPS shellsmooth_model TBB::tbb)
