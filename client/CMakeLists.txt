find_package(CLI11 CONFIG REQUIRED)

# The CLI's commands as a library, so tests can drive them in-process.
add_library(shellsmooth_cli STATIC
  cli_common.cc report_table.cc quality_command.cc convert_command.cc inspect_command.cc)
target_include_directories(shellsmooth_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_cli
  PUBLIC CLI11::CLI11 shellsmooth_core shellsmooth_proto_convert
  PRIVATE shellsmooth_warnings)

add_executable(shellsmooth main.cc)
target_link_libraries(shellsmooth PRIVATE shellsmooth_cli shellsmooth_warnings)
