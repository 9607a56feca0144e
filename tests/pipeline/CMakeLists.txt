# SmoothOptions: the one validation of a job's options and the value each stage runs with.
shellsmooth_add_test(pipeline_options_test smooth_options_test.cc LIBS shellsmooth_pipeline)
# SmoothOptions::fixed_nodes: fixed nodes stay bit-identical through both stages.
shellsmooth_add_test(pipeline_fixed_nodes_test fixed_nodes_test.cc LIBS shellsmooth_pipeline)
# Extremes never worse on every bundled case and stage; the large case is labelled slow.
shellsmooth_add_test(pipeline_extremes_test extremes_never_worse_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
shellsmooth_add_test(pipeline_extremes_slow_test extremes_never_worse_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files LABELS slow)
target_compile_definitions(pipeline_extremes_slow_test PRIVATE SHELLSMOOTH_SLOW_CASES)
# The move limit (SmoothOptions::max_move) on every bundled case and stage; the large case is
# labelled slow.
shellsmooth_add_test(pipeline_max_move_test max_move_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
shellsmooth_add_test(pipeline_max_move_slow_test max_move_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files LABELS slow)
target_compile_definitions(pipeline_max_move_slow_test PRIVATE SHELLSMOOTH_SLOW_CASES)
# --fix-nodes, --fix-set, --select (elements=, pid= on a deck) on every bundled case and the stages
# global and both: held nodes bit-identical, nothing inverted; the large case is labelled slow.
shellsmooth_add_test(pipeline_anchors_test anchors_sweep_test.cc
  LIBS shellsmooth_cli_smoothing shellsmooth_pipeline shellsmooth_files shellsmooth_proto_convert)
shellsmooth_add_test(pipeline_anchors_slow_test anchors_sweep_test.cc
  LIBS shellsmooth_cli_smoothing shellsmooth_pipeline shellsmooth_files shellsmooth_proto_convert
  LABELS slow)
target_compile_definitions(pipeline_anchors_slow_test PRIVATE SHELLSMOOTH_SLOW_CASES)
# Why an element still fails (SmoothResult::local.causes); the large case is labelled slow.
shellsmooth_add_test(pipeline_failure_causes_test failure_causes_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
shellsmooth_add_test(pipeline_failure_causes_slow_test failure_causes_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files LABELS slow)
target_compile_definitions(pipeline_failure_causes_slow_test PRIVATE SHELLSMOOTH_SLOW_CASES)
# Quality criteria sets (LocalSmoothOptions::criteria) with the NX Nastran preset on every bundled
# case; the large case is labelled slow.
shellsmooth_add_test(pipeline_criteria_test criteria_sets_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files)
shellsmooth_add_test(pipeline_criteria_slow_test criteria_sets_test.cc
  LIBS shellsmooth_pipeline shellsmooth_files LABELS slow)
target_compile_definitions(pipeline_criteria_slow_test PRIVATE SHELLSMOOTH_SLOW_CASES)
