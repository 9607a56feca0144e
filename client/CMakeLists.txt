find_package(CLI11 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)

# The CLI's in-process commands as a library, so tests can drive them.
add_library(shellsmooth_cli STATIC
  cli_common.cc report_table.cc quality_command.cc convert_command.cc inspect_command.cc)
target_include_directories(shellsmooth_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_cli
  PUBLIC CLI11::CLI11 shellsmooth_core shellsmooth_proto_convert
  PRIVATE shellsmooth_warnings)

# Remote mode: the gRPC client library and the job commands (submit, watch, fetch, ...).
add_subdirectory(remote)
# Python client (stubs generated into the build tree).
add_subdirectory(python)

# HTML pages of smoothing reports and batch summaries (pure functions of the report protos).
add_library(shellsmooth_html_report STATIC html_report.cc svg_plot.cc)
target_include_directories(shellsmooth_html_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_html_report
  PUBLIC shellsmooth_proto
  PRIVATE shellsmooth_quality shellsmooth_base absl::strings absl::str_format shellsmooth_warnings)

# Commands that run locally or remotely: smooth and batch, and the smoothing flags they share.
add_library(shellsmooth_cli_smoothing STATIC smooth_flags.cc smooth_command.cc smooth_deck.cc
            batch_command.cc batch_remote.cc)
target_include_directories(shellsmooth_cli_smoothing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_cli_smoothing
  PUBLIC shellsmooth_cli shellsmooth_remote shellsmooth_pipeline shellsmooth_deck
         shellsmooth_selection shellsmooth_proto_convert
  PRIVATE shellsmooth_html_report shellsmooth_cad_geometry OpenSSL::Crypto shellsmooth_warnings)

add_executable(shellsmooth main.cc)
target_link_libraries(shellsmooth PRIVATE shellsmooth_cli_smoothing shellsmooth_warnings)
