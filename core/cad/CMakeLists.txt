# CAD geometry (docs/formats.md "CAD geometry"). Three libraries, none a core module of the
# installed package (they are linked by the CLI and the server only):
#   shellsmooth_cad_format    CAD formats by file extension; always built.
#   shellsmooth_cad           STEP / IGES / BREP through OpenCASCADE (Debian libocct-*-dev 7.6),
#                             tessellated into the faceted Brep; built when OpenCASCADE is
#                             installed (.ci/install-deps); the container image installs its
#                             runtime libraries (docker/runtime-packages.txt).
#   shellsmooth_cad_geometry  a job's geometry from a file or upload bytes (cad_geometry.h);
#                             always built, reading CAD through shellsmooth_cad when it exists
#                             (SHELLSMOOTH_HAVE_CAD) and answering FAILED_PRECONDITION otherwise.
add_library(shellsmooth_cad_format STATIC cad_format.cc)
target_include_directories(shellsmooth_cad_format PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shellsmooth_cad_format
  PUBLIC shellsmooth_common shellsmooth_base
  PRIVATE shellsmooth_warnings)

find_package(OpenCASCADE CONFIG QUIET)
if(OpenCASCADE_FOUND)
  add_library(shellsmooth_cad STATIC cad_reader.cc)
  target_include_directories(shellsmooth_cad PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_include_directories(shellsmooth_cad SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_link_libraries(shellsmooth_cad
    PUBLIC shellsmooth_common shellsmooth_build shellsmooth_base shellsmooth_cad_format
    PRIVATE shellsmooth_warnings TKernel TKMath TKG3d TKBRep TKTopAlgo TKMesh TKXSBase TKSTEP
            TKIGES)
else()
  message(STATUS "OpenCASCADE not found: shellsmooth_cad (STEP / IGES geometry) is not built")
endif()

add_library(shellsmooth_cad_geometry STATIC cad_geometry.cc)
target_include_directories(shellsmooth_cad_geometry
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shellsmooth_cad_geometry
  PUBLIC shellsmooth_common shellsmooth_cad_format shellsmooth_files
  PRIVATE shellsmooth_warnings)
if(TARGET shellsmooth_cad)
  target_link_libraries(shellsmooth_cad_geometry PRIVATE shellsmooth_cad)
  target_compile_definitions(shellsmooth_cad_geometry PRIVATE SHELLSMOOTH_HAVE_CAD=1)
endif()
