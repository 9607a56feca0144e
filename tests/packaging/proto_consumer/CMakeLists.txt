# A consumer of the installed shellsmooth with its proto component (tests/packaging): options
# from protobuf JSON, the core smoother, the report as protobuf JSON.
cmake_minimum_required(VERSION 3.25)
project(shellsmooth_proto_consumer LANGUAGES CXX)

find_package(shellsmooth 0.1 CONFIG REQUIRED COMPONENTS proto)

add_executable(proto_consumer main.cc)
target_link_libraries(proto_consumer PRIVATE shellsmooth::proto_convert shellsmooth::core)
