# The core: geometry, mesh, metrics, parametrisation, smoothers, file formats.
# Depends on Eigen, SuperLU, oneTBB and Abseil only — never on gRPC or protobuf.
#
# One static library per module (shellsmooth_<module>, created with shellsmooth_core_module);
# `shellsmooth_core` links them all.

# shellsmooth_core_module(NAME SOURCES src... [DEPS target...])
function(shellsmooth_core_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_link_libraries(${name}
    PUBLIC shellsmooth_common ${ARG_DEPS}
    PRIVATE shellsmooth_warnings)
  set_property(GLOBAL APPEND PROPERTY SHELLSMOOTH_CORE_MODULES ${name})
endfunction()

# Source-tree include paths hold for the build only; installed targets get
# <prefix>/include/shellsmooth instead (cmake/install.cmake).
add_library(shellsmooth_common INTERFACE)
target_include_directories(shellsmooth_common INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_features(shellsmooth_common INTERFACE cxx_std_20)
target_link_libraries(shellsmooth_common INTERFACE
  Eigen3::Eigen absl::status absl::statusor absl::strings absl::str_format
  absl::flat_hash_map absl::span Threads::Threads)

# Lowest first; tools/check_include_dag.py (ctest core_include_dag) fails on an include cycle.
foreach(module common brep io quality spatial param geometry smooth optimise pipeline deck selection cad)
  add_subdirectory(${module})
endforeach()

get_property(modules GLOBAL PROPERTY SHELLSMOOTH_CORE_MODULES)
add_library(shellsmooth_core INTERFACE)
target_link_libraries(shellsmooth_core INTERFACE ${modules})
