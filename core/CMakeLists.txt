# shellsmooth_core: geometry, mesh, metrics, parametrisation, smoothers, file formats.
# Depends on Eigen, SuperLU, oneTBB and Abseil only — never on gRPC or protobuf.
add_library(shellsmooth_core)
target_include_directories(shellsmooth_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsmooth_core
  PUBLIC Eigen3::Eigen superlu::superlu TBB::tbb
         absl::status absl::statusor absl::strings absl::str_format absl::flat_hash_map
         absl::span Threads::Threads
  PRIVATE shellsmooth_warnings)

# Each module adds its sources with target_sources(shellsmooth_core PRIVATE ...).
foreach(module common brep mesh io quality param smooth optimise)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
