# Tests of core/cad (STEP / IGES / BREP geometry through OpenCASCADE), when it is built.
if(TARGET shellsmooth_cad)
  find_package(OpenCASCADE CONFIG QUIET)
  shellsmooth_add_test(cad_test cad_reader_test.cc
    LIBS shellsmooth_cad shellsmooth_geometry shellsmooth_deck TKernel TKMath TKBRep TKXSBase
         TKSTEP TKIGES)
  target_include_directories(cad_test SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
endif()
# The job geometry reader as built without OpenCASCADE (its own copy of cad_geometry.cc, no
# SHELLSMOOTH_HAVE_CAD), in every configuration.
shellsmooth_add_test(cad_geometry_test cad_geometry_test.cc
  ${PROJECT_SOURCE_DIR}/core/cad/cad_geometry.cc
  LIBS shellsmooth_cad_format shellsmooth_files)
