# Debian package of the programs:  cpack -G DEB --config <build>/CPackConfig.cmake
#
# shellsmooth_<version>-1_<arch>.deb holds /usr/bin/shellsmooth and /usr/bin/shellsmooth-server
# (the install component `runtime`; headers, static libraries and the CMake package stay out).
# Its Depends come from dpkg-shlibdeps, i.e. the Debian packages that own the shared libraries
# the programs load (libgrpc++1.51, libprotobuf32, libtbb12, ...), never -dev packages.

set(SHELLSMOOTH_PACKAGE_MAINTAINER "shellsmooth maintainers <shellsmooth@invalid>" CACHE STRING
    "Maintainer field of the Debian package (Name <email>)")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME shellsmooth)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR shellsmooth)
set(CPACK_PACKAGE_CONTACT "${SHELLSMOOTH_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "smoothing of shell meshes on faceted B-rep geometry (CLI and gRPC server)")
# Extended description: lines below 80 columns, "." for an empty line (Debian policy 5.6.13).
set(CPACK_PACKAGE_DESCRIPTION
    "shellsmooth moves the nodes of quad-dominant shell meshes along the edges and\n\
across the faces of their faceted B-rep geometry so that element quality\n\
improves (taper, angles, distortion), every node stays on the geometry and no\n\
element inverts: global smoothing (tangent-constrained Laplacian on edges,\n\
Knupp variational smoothing on faces) and local optimisation on a target\n\
metric under constraints.\n\
.\n\
This package holds the command-line program shellsmooth (smooth, quality,\n\
convert, inspect, batch and remote jobs) and the gRPC service\n\
shellsmooth-server.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Only the programs: build dir, project, install component, subdirectory.
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};shellsmooth;runtime;/")
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # shellsmooth_0.1.0-1_amd64.deb
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${SHELLSMOOTH_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)

include(CPack)
