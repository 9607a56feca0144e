# Install rules and the CMake package (included by the top-level CMakeLists.txt after every
# subdirectory, so every target exists).
#
#   cmake --install build --prefix P
#     P/bin/shellsmooth, P/bin/shellsmooth-server                      (component runtime)
#     P/include/shellsmooth/core/**.h, proto/convert/*.h, shellsmooth/v1/*.pb.h
#     P/lib/libshellsmooth_*.a
#     P/lib/cmake/shellsmooth/shellsmooth-config.cmake (+ version, targets)  (component development)
#
# Consumers: find_package(shellsmooth CONFIG REQUIRED [COMPONENTS proto]) and link
# shellsmooth::core (every core module) or shellsmooth::proto / shellsmooth::proto_convert,
# compiled with -I P/include/shellsmooth so that "core/io/mesh_files.h" resolves as in the tree.
#
# Nothing here names a header or a core module: headers are installed by directory, modules
# come from the SHELLSMOOTH_CORE_MODULES property (core/CMakeLists.txt), and the packages the
# config must find come from the targets' link interfaces.

include(CMakePackageConfigHelpers)

# SHELLSMOOTH_INSTALL_INCLUDEDIR: set by the top-level CMakeLists.txt (proto/ uses it too).
set(SHELLSMOOTH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/shellsmooth)

# ---- programs ----
foreach(program shellsmooth shellsmooth-server)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  endif()
endforeach()

# ---- headers ----
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/
        DESTINATION ${SHELLSMOOTH_INSTALL_INCLUDEDIR}/core
        COMPONENT development
        FILES_MATCHING PATTERN "*.h")
# The proto headers: proto/CMakeLists.txt (it knows where protoc writes them).

# ---- libraries ----
# shellsmooth_install_export(SET name TARGETS t...): installs the static libraries of `t` into
# one export set, exported as shellsmooth::<t without its shellsmooth_ prefix>, and leaves in
# SHELLSMOOTH_<SET>_DEPENDENCIES the find_dependency() lines for the imported targets their
# link interfaces name (Eigen3::Eigen -> find_dependency(Eigen3 CONFIG), ...).
set(_shellsmooth_known_packages
  # namespace  find_dependency arguments (in this order: Protobuf before gRPC)
  "Threads|Threads"
  "ZLIB|ZLIB"
  "Eigen3|Eigen3 CONFIG"
  "absl|absl CONFIG"
  "superlu|superlu CONFIG"
  "TBB|TBB CONFIG"
  "NLopt|NLopt CONFIG"
  "protobuf|Protobuf"
  "gRPC|gRPC CONFIG"
  "CLI11|CLI11 CONFIG"
  "OpenSSL|OpenSSL")

function(shellsmooth_install_export)
  cmake_parse_arguments(ARG "" "SET" "TARGETS" ${ARGN})
  set(namespaces)
  foreach(target ${ARG_TARGETS})
    string(REGEX REPLACE "^shellsmooth_" "" export_name ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
    if(NOT TARGET shellsmooth::${export_name})
      add_library(shellsmooth::${export_name} ALIAS ${target})
    endif()
    get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
    if(links)
      string(REGEX MATCHALL "[A-Za-z0-9_]+::" found "${links}")
      list(APPEND namespaces ${found})
    endif()
  endforeach()
  install(TARGETS ${ARG_TARGETS} EXPORT shellsmooth-${ARG_SET}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
          INCLUDES DESTINATION ${SHELLSMOOTH_INSTALL_INCLUDEDIR})
  install(EXPORT shellsmooth-${ARG_SET}-targets
          NAMESPACE shellsmooth::
          DESTINATION ${SHELLSMOOTH_INSTALL_CMAKEDIR}
          COMPONENT development)

  list(TRANSFORM namespaces REPLACE "::$" "")
  list(REMOVE_DUPLICATES namespaces)
  list(REMOVE_ITEM namespaces shellsmooth)
  set(lines "")
  foreach(entry ${_shellsmooth_known_packages})
    string(REPLACE "|" ";" entry "${entry}")
    list(GET entry 0 ns)
    list(GET entry 1 args)
    if(ns IN_LIST namespaces)
      string(APPEND lines "find_dependency(${args})\n")
      list(REMOVE_ITEM namespaces ${ns})
    endif()
  endforeach()
  foreach(ns ${namespaces})
    message(WARNING "shellsmooth package: the ${ARG_SET} targets link ${ns}::..., which "
                    "cmake/install.cmake does not know; the installed config assumes "
                    "find_dependency(${ns} CONFIG). Add it to _shellsmooth_known_packages.")
    string(APPEND lines "find_dependency(${ns} CONFIG)\n")
  endforeach()
  set(SHELLSMOOTH_${ARG_SET}_DEPENDENCIES "${lines}" PARENT_SCOPE)
endfunction()

# core: the interface targets, every module, and the (link-only) warning flags the modules link
# privately, which a static library's export must carry.
get_property(_shellsmooth_modules GLOBAL PROPERTY SHELLSMOOTH_CORE_MODULES)
shellsmooth_install_export(SET core
  TARGETS shellsmooth_warnings shellsmooth_common ${_shellsmooth_modules} shellsmooth_core)

# proto: the generated messages and stubs, and their conversion to / from the core types.
set(_shellsmooth_proto_targets)
foreach(target shellsmooth_proto shellsmooth_proto_convert)
  if(TARGET ${target})
    list(APPEND _shellsmooth_proto_targets ${target})
  endif()
endforeach()
if(_shellsmooth_proto_targets)
  shellsmooth_install_export(SET proto TARGETS ${_shellsmooth_proto_targets})
endif()

# ---- package config ----
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/shellsmooth-config.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/shellsmooth-config.cmake
  INSTALL_DESTINATION ${SHELLSMOOTH_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API, so only the same major.minor is compatible.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/cmake/shellsmooth-config-version.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/shellsmooth-config.cmake
              ${PROJECT_BINARY_DIR}/cmake/shellsmooth-config-version.cmake
        DESTINATION ${SHELLSMOOTH_INSTALL_CMAKEDIR}
        COMPONENT development)
