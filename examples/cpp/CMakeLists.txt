# A program built against an installed shellsmooth (cmake --install <build> --prefix P):
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=P
#   cmake --build build-example
#   build-example/smooth_example tests/data/smoke_bent_strip/geometry.msh.gz \
#       tests/data/smoke_bent_strip/mesh.msh.gz smoothed.msh
cmake_minimum_required(VERSION 3.25)
project(shellsmooth_example LANGUAGES CXX)

find_package(shellsmooth 0.1 CONFIG REQUIRED)

add_executable(smooth_example smooth_example.cc)
target_link_libraries(smooth_example PRIVATE shellsmooth::core)
