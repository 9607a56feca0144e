# SmoothOptions: the one validation of a job's options and the value each stage runs with.
shellsmooth_add_test(pipeline_options_test smooth_options_test.cc LIBS shellsmooth_pipeline)
# SmoothOptions::fixed_nodes: fixed nodes stay bit-identical through both stages.
shellsmooth_add_test(pipeline_fixed_nodes_test fixed_nodes_test.cc LIBS shellsmooth_pipeline)
