# CPack: `cpack -G DEB` in the build directory makes build/cfid_<version>_<arch>.deb from the
# install rules (cmake/install.cmake), installed under /usr. Its Depends are what
# dpkg-shlibdeps finds the programs and libraries linked with (libfcl, libceres, liblcm, ...);
# what only some commands need is recommended. docs/install.md.
if(NOT CFID_PUBLIC_LIBRARY_TYPE STREQUAL "SHARED")
  return()
endif()
set(CFID_MAINTAINER "cfid maintainers <cfid@example.org>" CACHE STRING "the .deb's Maintainer")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cfid)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "cfid")
set(CPACK_PACKAGE_CONTACT "${CFID_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "contact formation identification from force/torque readings")
set(CPACK_PACKAGE_DESCRIPTION
    "cfid identifies, from force/torque readings alone, which contact formation a robot-held part is in during a demonstrated assembly, and writes the demonstrated path as a plan file. Programs (cfid, cfid-estimator, cfid-ft-driver, cfid-exporter, cfid-lcm-spy), the libraries and headers an executor links (cfid::plan, cfid::filter, cfid::lcmtypes; CMake package and pkg-config files), the bundled tasks and configs.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CFID_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The package's own libraries, so that dpkg-shlibdeps resolves the programs' links to them.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_BINARY_DIR}/lib)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
# `model show --png` (graphviz), `identify --plot` (matplotlib), cfid-lcm-spy (Java, LCM's jar).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "graphviz, python3-matplotlib, default-jre-headless, liblcm-java, libjchart2d-java")
# Linking against the installed headers (docs/install.md).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libeigen3-dev, libyaml-cpp-dev, liblcm-dev, libglib2.0-dev, cmake, pkg-config")
include(CPack)
