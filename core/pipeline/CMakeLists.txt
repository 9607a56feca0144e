# shellsmooth_pipeline: the top of the core — SmoothOptions and their validation, SmoothMesh (bind,
# global and local stage, valid-out check, quality before / after) and RunSmoothingJob (read →
# prepare → smooth), which the CLI and the server call.
shellsmooth_core_module(shellsmooth_pipeline
  SOURCES smooth_options.cc smooth_mesh.cc smoothing_job.cc
  DEPS shellsmooth_global_smoother shellsmooth_optimise shellsmooth_files shellsmooth_geometry
       shellsmooth_quality)
