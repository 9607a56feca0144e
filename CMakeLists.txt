cmake_minimum_required(VERSION 3.25)
project(shellsmooth VERSION 0.1.0 LANGUAGES CXX)

# shellsmooth: smoothing of shell meshes on faceted B-rep geometry.
# Everything comes from Debian 12 packages (see README "Set-up"); nothing is downloaded.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
# Installed headers keep their source-tree paths below this ("core/io/mesh_files.h").
set(SHELLSMOOTH_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/shellsmooth)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(SHELLSMOOTH_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(SHELLSMOOTH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(SHELLSMOOTH_WERROR "Treat warnings in our code as errors" OFF)

option(SHELLSMOOTH_TSAN "Build with ThreadSanitizer (clang; tests/server/tsan.supp, .ci/tsan)" OFF)

if(SHELLSMOOTH_SANITIZE AND SHELLSMOOTH_TSAN)
  message(FATAL_ERROR "SHELLSMOOTH_SANITIZE (ASan + UBSan) and SHELLSMOOTH_TSAN (ThreadSanitizer) "
                      "cannot be combined in one build: configure one build directory for each "
                      "(presets asan-ubsan and tsan)")
endif()
if(SHELLSMOOTH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SHELLSMOOTH_TSAN)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SHELLSMOOTH_TSAN needs clang (-DCMAKE_CXX_COMPILER=clang++ or the tsan "
                        "preset); the compiler is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Third-party packages (Debian). Protobuf must be found before gRPC (module mode).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(superlu CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Warnings for our own targets only (generated proto code gets none).
add_library(shellsmooth_warnings INTERFACE)
target_compile_options(shellsmooth_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough
  $<$<BOOL:${SHELLSMOOTH_WERROR}>:-Werror>)

enable_testing()

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(tools)
add_subdirectory(tests)

# `cmake --install` (programs, headers, static libraries, CMake package) and `cpack -G DEB`.
include(cmake/install.cmake)
include(cmake/packaging.cmake)
