# shellsmooth_remote: the gRPC client library of remote mode and the job sub-commands
# (submit, watch, fetch, cancel, jobs, health). Wired into the CLI by client/CMakeLists.txt.
add_library(shellsmooth_remote STATIC remote_client.cc job_commands.cc retry_policy.cc)
target_include_directories(shellsmooth_remote PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_remote
  PUBLIC shellsmooth_proto shellsmooth_proto_convert shellsmooth_files shellsmooth_deck shellsmooth_cli
         shellsmooth_cad_format
         CLI11::CLI11 gRPC::grpc++
  PRIVATE shellsmooth_warnings)
