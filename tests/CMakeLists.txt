include(GoogleTest)

# The real cases are bundled under tests/data (tests/common/test_data.h); SHELLSMOOTH_DATA_DIR
# in the environment adds extra case folders at run time.

add_library(shellsmooth_test_support INTERFACE)
target_include_directories(shellsmooth_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(shellsmooth_test_support INTERFACE
  SHELLSMOOTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHELLSMOOTH_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(shellsmooth_test_support INTERFACE GTest::gtest_main GTest::gmock
                      shellsmooth_base)

# shellsmooth_add_test(NAME src... [LABELS l...] [LIBS lib...] [TEST_PREFIX p]) — link only the module
# libraries the test needs (e.g. LIBS shellsmooth_quality), so one module cannot break another.
# Tests that need real data use SHELLSMOOTH_REQUIRE_CASE (tests/common/test_data.h) and read
# files with ReadFileContent (tests/common/test_files.h).
# One GoogleTest binary; every TEST becomes one ctest test. Label slow sweeps "slow"
# (excluded from the default run: ctest -LE slow).
function(shellsmooth_add_test name)
  cmake_parse_arguments(ARG "" "TEST_PREFIX" "LABELS;LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE shellsmooth_test_support
                        shellsmooth_warnings ${ARG_LIBS})
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${ARG_TEST_PREFIX}" DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

# Every folder of tests/ with a CMakeLists.txt (one per module, mirroring the source tree).
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
