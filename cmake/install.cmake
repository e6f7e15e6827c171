# What `cmake --install BUILD --prefix P` puts where (GNUInstallDirs), and the CMake package
# (find_package(cfid CONFIG)) and pkg-config files a downstream project links with. Layout and
# use: docs/install.md.
#
#   bin/                      cfid, cfid-estimator, cfid-ft-driver, cfid-exporter, cfid-monitor,
#                             cfid-lcm-spy
#   lib/                      libcfid_{common,model,filter,plan,wire_check}.so (SONAME .so.0.1)
#   lib/cmake/cfid/           cfid-config.cmake, cfid-config-version.cmake, the targets
#   lib/pkgconfig/            cfid-plan.pc, cfid-filter.pc, cfid-lcmtypes.pc
#   include/cfid/             the public headers by their repository paths ("plan/plan_file.h",
#                             "estimator/model/model.h") and the LCM types ("cfid/wrench_t.hpp")
#   share/cfid/config/        estimator.yaml, ft_driver*.yaml, tasks/, demos/
#   share/cfid/lcmtypes/      the .lcm definitions
#   share/cfid/tools/         plot_identify.py (cfid identify --plot)
#   share/java/               cfid_lcmtypes.jar (cfid-lcm-spy)
#   share/doc/cfid/           README and docs
#
# The fuzz build (static, sanitized) installs nothing.
if(NOT CFID_PUBLIC_LIBRARY_TYPE STREQUAL "SHARED")
  return()
endif()
include(CMakePackageConfigHelpers)

set(CFID_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/cfid)
set(CFID_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/cfid)
set(CFID_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/cfid)
# While the major version is 0, a minor version may break the ABI: the SONAME carries both.
set(CFID_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

# The libraries a downstream project links, as cfid::<name without cfid_>. cfid::plan needs
# cfid::model and cfid::common (a plan is checked against a model); cfid::filter the same two.
# Their headers include each other by repository paths, hence one include root.
set(CFID_CORE_LIBRARIES cfid_common cfid_model cfid_filter cfid_plan)
set(CFID_LCM_LIBRARIES cfid_lcmtypes cfid_wire_check)
foreach(lib IN LISTS CFID_CORE_LIBRARIES CFID_LCM_LIBRARIES)
  string(REGEX REPLACE "^cfid_" "" name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${lib} INTERFACE $<INSTALL_INTERFACE:${CFID_INSTALL_INCLUDEDIR}>)
  get_target_property(type ${lib} TYPE)
  if(type STREQUAL "SHARED_LIBRARY")
    set_target_properties(${lib} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${CFID_SOVERSION})
  endif()
endforeach()

# Two export sets: the LCM types need LCM's pkg-config file downstream, a plan reader does not.
install(TARGETS ${CFID_CORE_LIBRARIES} EXPORT cfid-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS ${CFID_LCM_LIBRARIES} EXPORT cfid-lcm-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT cfid-targets NAMESPACE cfid:: DESTINATION ${CFID_INSTALL_CMAKEDIR})
install(EXPORT cfid-lcm-targets NAMESPACE cfid:: DESTINATION ${CFID_INSTALL_CMAKEDIR})

# Headers of the exported libraries, by their repository paths. qhull_run.h is private to
# cfid_model (it includes qhull's own headers).
foreach(dir common estimator/model estimator/filter plan)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CFID_INSTALL_INCLUDEDIR}/${dir}
    FILES_MATCHING PATTERN "*.h"
    PATTERN "cli" EXCLUDE
    PATTERN "qhull_run.h" EXCLUDE)
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/lcmtypes/wire_check.h DESTINATION ${CFID_INSTALL_INCLUDEDIR}/lcmtypes)
install(DIRECTORY ${CFID_LCM_CPP_DIR}/cfid DESTINATION ${CFID_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")

# The package: its config finds what the exported targets' interfaces name (Eigen3,
# yaml-cpp, Threads; LCM for cfid::lcmtypes), nothing of what the libraries link PRIVATE.
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/cfid-config.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/cfid-config.cmake INSTALL_DESTINATION ${CFID_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/cfid-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/cfid-config.cmake ${CMAKE_BINARY_DIR}/cmake/cfid-config-version.cmake
  DESTINATION ${CFID_INSTALL_CMAKEDIR})

# pkg-config files, relocatable: the prefix is found from the .pc file's own folder, so the
# same files serve `cmake --install --prefix P`, the .deb and a tree unpacked anywhere.
file(RELATIVE_PATH CFID_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" CFID_PC_TO_PREFIX "${CFID_PC_TO_PREFIX}")
foreach(pc cfid-plan cfid-filter cfid-lcmtypes)
  configure_file(${CMAKE_CURRENT_LIST_DIR}/${pc}.pc.in ${CMAKE_BINARY_DIR}/cmake/${pc}.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/cmake/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

# The programs. They find the libraries through their RPATH ($ORIGIN/../lib) and their data
# (plot_identify.py) as share/cfid beside bin/ (tools/data_dir.h).
install(TARGETS cfid cfid-estimator cfid-ft-driver cfid-exporter cfid-monitor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# As cfid-lcm-spy: Debian's liblcm-bin owns /usr/bin/lcm-spy.
install(PROGRAMS ${CMAKE_BINARY_DIR}/tools/installed/lcm-spy DESTINATION ${CMAKE_INSTALL_BINDIR}
  RENAME cfid-lcm-spy)
# The types jar exists only when a JDK was found (lcmtypes/CMakeLists.txt).
if(CFID_TYPES_JAR_ENABLED)
  install(FILES ${CMAKE_BINARY_DIR}/share/java/cfid_lcmtypes.jar DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
endif()

# The data: the bundled tasks, configs and demonstration (the same layout as config/, so the
# configs' relative paths hold), the LCM definitions, the plot script.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CFID_INSTALL_DATADIR}/config)
file(GLOB CFID_LCM_DEFINITIONS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
install(FILES ${CFID_LCM_DEFINITIONS} DESTINATION ${CFID_INSTALL_DATADIR}/lcmtypes)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/plot_identify.py DESTINATION ${CFID_INSTALL_DATADIR}/tools)

# The docs, laid out as in the repository so that the README's links hold.
file(GLOB CFID_DOCS ${PROJECT_SOURCE_DIR}/docs/*.md ${PROJECT_SOURCE_DIR}/docs/*.png)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${CFID_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES ${PROJECT_SOURCE_DIR}/drivers/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/drivers)
