# Python client (client/python): stubs generated from the proto into the build tree
# (<build>/python), next to nothing committed. Use with
#   PYTHONPATH=<build>/python:<source>/client/python /usr/bin/python3 example_smooth.py ...
set(python_out ${CMAKE_BINARY_DIR}/python)
file(MAKE_DIRECTORY ${python_out})
file(GLOB python_protos CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/proto/shellsmooth/v1/*.proto)
set(python_stubs)
foreach(proto ${python_protos})
  get_filename_component(name ${proto} NAME_WE)
  list(APPEND python_stubs ${python_out}/shellsmooth/v1/${name}_pb2.py
                           ${python_out}/shellsmooth/v1/${name}_pb2_grpc.py)
endforeach()
add_custom_command(
  OUTPUT ${python_stubs}
  COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR}/proto
          --python_out=${python_out} --grpc_out=${python_out}
          --plugin=protoc-gen-grpc=/usr/bin/grpc_python_plugin ${python_protos}
  DEPENDS ${python_protos}
  COMMENT "protoc --python_out shellsmooth/v1"
  VERBATIM)
add_custom_target(shellsmooth_python_stubs ALL DEPENDS ${python_stubs})
