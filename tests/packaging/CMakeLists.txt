# Packaging tests (label "package"): the install tree, a C++ consumer of the CMake package, the
# Debian package and the Python client package, each used as a user would (package_test.py).
# They need the whole build (`cmake --install` installs every library) and write below
# <build>/packaging. package_deb runs cpack (strip + dpkg-shlibdeps); package_python builds the
# Python package in place (client/python/build, git-ignored), hence the lock.
if(NOT TARGET shellsmooth OR NOT TARGET shellsmooth-server)
  return()
endif()

get_property(_package_modules GLOBAL PROPERTY SHELLSMOOTH_CORE_MODULES)
set(_package_libraries)
foreach(target ${_package_modules} shellsmooth_proto shellsmooth_proto_convert)
  list(APPEND _package_libraries $<TARGET_FILE_NAME:${target}>)
endforeach()
list(JOIN _package_libraries "," _package_libraries)
# Sanitized builds: the consumer must link the same runtime as the installed libraries.
set(_package_cxx_flags "")
if(SHELLSMOOTH_SANITIZE)
  set(_package_cxx_flags "-fsanitize=address,undefined -fno-omit-frame-pointer")
endif()

set(_package_test /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/package_test.py)
set(_package_args
  --build ${PROJECT_BINARY_DIR} --source ${PROJECT_SOURCE_DIR}
  --cmake ${CMAKE_COMMAND} --cpack ${CMAKE_CPACK_COMMAND} --generator ${CMAKE_GENERATOR}
  --cxx ${CMAKE_CXX_COMPILER} "--cxx-flags=${_package_cxx_flags}" --version ${PROJECT_VERSION}
  --libdir ${CMAKE_INSTALL_LIBDIR} "--libraries=${_package_libraries}")

add_test(NAME package_install COMMAND ${_package_test} install ${_package_args})
set_tests_properties(package_install PROPERTIES
  LABELS package FIXTURES_SETUP shellsmooth_installed_prefix TIMEOUT 120)

foreach(consumer cpp_example proto_consumer)
  add_test(NAME package_${consumer} COMMAND ${_package_test} ${consumer} ${_package_args})
  set_tests_properties(package_${consumer} PROPERTIES
    LABELS package FIXTURES_REQUIRED shellsmooth_installed_prefix TIMEOUT 300)
endforeach()

add_test(NAME package_deb COMMAND ${_package_test} deb ${_package_args})
set_tests_properties(package_deb PROPERTIES LABELS package TIMEOUT 300)

add_test(NAME package_python COMMAND ${_package_test} python ${_package_args})
set_tests_properties(package_python PROPERTIES
  LABELS package TIMEOUT 300 RESOURCE_LOCK client_python_in_place_build)
