# shellsmooth_cad: STEP / IGES / BREP geometry through OpenCASCADE (Debian libocct-*-dev 7.6),
# tessellated into the faceted Brep. Built when OpenCASCADE is installed (.ci/install-deps).
# Linked by the CLI (`smooth --geometry part.step`); the container image installs its runtime
# libraries (docker/runtime-packages.txt).
find_package(OpenCASCADE CONFIG QUIET)
if(NOT OpenCASCADE_FOUND)
  message(STATUS "OpenCASCADE not found: shellsmooth_cad (STEP / IGES geometry) is not built")
  return()
endif()
add_library(shellsmooth_cad STATIC cad_reader.cc)
target_include_directories(shellsmooth_cad PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_include_directories(shellsmooth_cad SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(shellsmooth_cad
  PUBLIC shellsmooth_common shellsmooth_build shellsmooth_base
  PRIVATE shellsmooth_warnings TKernel TKMath TKG3d TKBRep TKTopAlgo TKMesh TKXSBase TKSTEP
          TKIGES)
