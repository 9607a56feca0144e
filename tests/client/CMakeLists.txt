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

# The HTML pages (client/html_report.h): the writer on an in-process report of the bundled
# sample, then the real CLI's pages (smooth --report-html locally and with --server, batch).
shellsmooth_add_test(html_report_test html_report_test.cc
  LIBS shellsmooth_html_report shellsmooth_smoothing shellsmooth_files shellsmooth_proto_convert)
if(TARGET shellsmooth-server)
  shellsmooth_add_test(cli_html_report_test cli_html_report_test.cc
    LIBS shellsmooth_html_report shellsmooth_proto_convert)
  add_dependencies(cli_html_report_test shellsmooth shellsmooth-server)
endif()
