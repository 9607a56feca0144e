# Wire schema (shellsmooth.v1) and the JSON report schema. Generated code lives only in the
# build tree, in its own target without our warning flags.
file(GLOB proto_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shellsmooth/v1/*.proto)
set(proto_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${proto_gen_dir})

set(health_proto /usr/share/grpc-proto/grpc/health/v1/health.proto)
set(generated_sources)
foreach(proto ${proto_files} ${health_proto})
  get_filename_component(name ${proto} NAME_WE)
  if(proto STREQUAL health_proto)
    set(rel grpc/health/v1)
    set(root /usr/share/grpc-proto)
  else()
    set(rel shellsmooth/v1)
    set(root ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  set(outs ${proto_gen_dir}/${rel}/${name}.pb.cc ${proto_gen_dir}/${rel}/${name}.pb.h
           ${proto_gen_dir}/${rel}/${name}.grpc.pb.cc ${proto_gen_dir}/${rel}/${name}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
      --proto_path=${root}
      --cpp_out=${proto_gen_dir}
      --grpc_out=${proto_gen_dir}
      --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
      ${proto}
    DEPENDS ${proto} protobuf::protoc gRPC::grpc_cpp_plugin
    COMMENT "protoc ${rel}/${name}.proto"
    VERBATIM)
  list(APPEND generated_sources ${outs})
endforeach()

add_library(shellsmooth_proto STATIC ${generated_sources})
target_include_directories(shellsmooth_proto PUBLIC $<BUILD_INTERFACE:${proto_gen_dir}>)
target_link_libraries(shellsmooth_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

# Core <-> proto conversion and JSON printing (docs/report.md, "Printing conventions").
add_library(shellsmooth_proto_convert STATIC
  convert/quality_convert.cc convert/json.cc convert/smoothing_convert.cc
  convert/selection_convert.cc convert/criteria_convert.cc)
target_include_directories(shellsmooth_proto_convert PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shellsmooth_proto_convert
  PUBLIC shellsmooth_proto shellsmooth_common shellsmooth_quality shellsmooth_msh
         shellsmooth_pipeline shellsmooth_selection
  PRIVATE shellsmooth_warnings)

# Installed headers (the libraries and their CMake export: cmake/install.cmake):
# <include>/shellsmooth/shellsmooth/v1/*.pb.h and <include>/shellsmooth/proto/convert/*.h.
install(DIRECTORY ${proto_gen_dir}/ DESTINATION ${SHELLSMOOTH_INSTALL_INCLUDEDIR}
        COMPONENT development FILES_MATCHING PATTERN "*.pb.h")
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/convert/
        DESTINATION ${SHELLSMOOTH_INSTALL_INCLUDEDIR}/proto/convert
        COMPONENT development FILES_MATCHING PATTERN "*.h")
