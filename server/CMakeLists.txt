# shellsmooth-server (docs/api.md): the gRPC service. The implementation is a library so the
# tests can run it behind an in-process channel.
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(ZLIB REQUIRED)

add_library(shellsmooth_service STATIC
  byte_size.cc content_hash.cc status_mapping.cc memory_budget.cc memory_estimate.cc
  call_watchdog.cc job_name.cc auth.cc job_runner.cc geometry_cache.cc upload.cc job.cc
  result_encoding.cc held_nodes.cc deck_job.cc state_store.cc job_manager.cc smoothing_service.cc state_restore.cc
  server_limits.cc server_setup.cc metrics.cc metrics_http.cc service_metrics.cc json_log.cc)
target_include_directories(shellsmooth_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_service
  PUBLIC shellsmooth_proto shellsmooth_proto_convert shellsmooth_build shellsmooth_msh
         shellsmooth_formats shellsmooth_files shellsmooth_quality shellsmooth_geometry
         shellsmooth_pipeline shellsmooth_deck shellsmooth_selection shellsmooth_cad_geometry
         gRPC::grpc++ gRPC::grpc++_reflection absl::time
         absl::synchronization absl::cleanup OpenSSL::Crypto ZLIB::ZLIB
  PRIVATE shellsmooth_warnings)

add_executable(shellsmooth-server main.cc)
target_link_libraries(shellsmooth-server PRIVATE shellsmooth_service CLI11::CLI11 shellsmooth_warnings)
