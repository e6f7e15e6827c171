cmake_minimum_required(VERSION 3.18)
project(cfid VERSION 0.1.0 LANGUAGES C CXX)

# cfid: contact formation identification from force/torque readings.
# Every dependency comes from Debian's packages (scripts/setup.sh installs them);
# nothing is vendored or downloaded at build time.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
include(GNUInstallDirs)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# The libFuzzer harnesses (tests/fuzz/): with clang only. Everything compiled in this build
# carries the sanitizers, so the product code under the harnesses is checked too; undefined
# behaviour aborts (no recovery) so that libFuzzer counts it as a crash. Build them in a build
# directory of their own (tests/fuzz/smoke.sh, benchmarks/fuzz.sh).
option(CFID_FUZZ "Build the libFuzzer harnesses (clang only)" OFF)
if(CFID_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CFID_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(CFID_SANITIZERS address,undefined,float-cast-overflow)
  add_compile_options(-fsanitize=fuzzer-no-link,${CFID_SANITIZERS} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${CFID_SANITIZERS})
endif()

# The libraries a downstream project links (cfid::common, cfid::model, cfid::filter,
# cfid::plan, cfid::wire_check; cmake/install.cmake) are shared, with a SONAME, as a .deb
# ships them: what they link PRIVATE (FCL, OctoMap, qhull, OpenSSL) stays out of a
# consumer's link line and find_package. The programs' own libraries stay static, linked into
# the programs and not installed. The fuzz build links everything statically.
option(CFID_SHARED "Build the public libraries as shared libraries" ON)
if(CFID_SHARED AND NOT CFID_FUZZ)
  set(CFID_PUBLIC_LIBRARY_TYPE SHARED)
  # A shared library names every library it needs: a consumer links it alone.
  string(APPEND CMAKE_SHARED_LINKER_FLAGS " -Wl,--no-undefined")
else()
  set(CFID_PUBLIC_LIBRARY_TYPE STATIC)
endif()
# Installed programs find the installed libraries beside them (bin/ and lib/ of one prefix),
# wherever the prefix is.
file(RELATIVE_PATH CFID_BIN_TO_LIB ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/${CFID_BIN_TO_LIB}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fcl REQUIRED)
find_package(octomap REQUIRED)
find_package(Ceres REQUIRED)
find_package(Qhull REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's LCM 1.3.1 ships no CMake package: use its pkg-config file.
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)
# The types jar (for lcm-spy) needs a JDK and LCM's jar; the programs do not, so the quick
# start (scripts/demo.sh) builds without them and scripts/test.sh installs them.
find_package(Java COMPONENTS Development)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java)
if(Java_FOUND AND LCM_JAR)
  set(CFID_TYPES_JAR_ENABLED ON)
else()
  set(CFID_TYPES_JAR_ENABLED OFF)
  message(STATUS "cfid: no JDK or no /usr/share/java/lcm.jar: the types jar for lcm-spy is not "
                 "built (apt-get install default-jdk-headless liblcm-java)")
endif()

# octomap's config exports variables, not targets.
add_library(cfid_octomap INTERFACE)
target_include_directories(cfid_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(cfid_octomap INTERFACE ${OCTOMAP_LIBRARIES})

# BUILD_TESTING (CTest's option, default ON): the tests and the benchmarks; OFF builds the
# product only.
include(CTest)
if(BUILD_TESTING)
  find_package(Catch2 2 REQUIRED)
endif()

# Sources include headers by their path from the repository root: "estimator/model/task.h".
include_directories(${CMAKE_SOURCE_DIR})

# Every library adds itself here; the `cfid` tool and the benchmarks link all of them.
add_library(cfid_all INTERFACE)

add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(estimator)
add_subdirectory(drivers)
add_subdirectory(plan)
add_subdirectory(planner_export)
add_subdirectory(monitor)
add_subdirectory(tools)
add_subdirectory(python)
if(BUILD_TESTING)
  add_subdirectory(tests)
  add_subdirectory(benchmarks)
endif()
# The examples build in-tree too (and their test runs them: tests/examples).
add_subdirectory(examples/follow_plan)

# The programs of the main job (scripts/run_chain.sh: the chain and the `cfid` command), built
# alone by the quick start: `cmake --build build --target cfid_chain`.
add_custom_target(cfid_chain)
add_dependencies(cfid_chain cfid cfid-ft-driver cfid-estimator cfid-exporter)

# cmake --install, the CMake package cfid::, pkg-config files, CPack's .deb.
include(cmake/install.cmake)
include(cmake/package.cmake)
