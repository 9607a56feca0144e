# CLI tests: drive the real `shellsmooth` binary in a subprocess.
shellsmooth_add_test(cli_bad_input_test cli_bad_input_test.cc LIBS absl::strings)
add_dependencies(cli_bad_input_test shellsmooth)
shellsmooth_add_test(cli_quality_test cli_quality_test.cc
  LIBS shellsmooth_proto_convert absl::strings)
add_dependencies(cli_quality_test shellsmooth)
shellsmooth_add_test(cli_inspect_test cli_inspect_test.cc LIBS shellsmooth_proto_convert)
add_dependencies(cli_inspect_test shellsmooth)
shellsmooth_add_test(cli_smooth_test cli_smooth_test.cc)
add_dependencies(cli_smooth_test shellsmooth)
