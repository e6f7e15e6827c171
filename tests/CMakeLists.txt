# Tests mirror the source folders. Unit tests are Catch2 v2 binaries registered with CTest;
# tests of whole processes start real processes talking LCM over udpm (ttl 0).
#
#   cfid_test(NAME SOURCES a.cc b.cc LIBS cfid_model ... [LABELS unit] [TIMEOUT 120])
# builds tests/<...>/NAME from SOURCES plus the shared Catch2 main and registers it.
add_library(cfid_catch_main OBJECT catch_main.cc)

# The larger data sets (physics-dev, physics-dev-2) are not part of the repository: the tests
# that use them look in CFID_SHARED_DIR/data and, when it is absent, are reported skipped by
# CTest (exit 77). What every other test needs is in the repository (tests/data/).
set(CFID_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "Folder holding data/physics-dev*/ for the tests that use the larger data sets")
if(IS_DIRECTORY "${CFID_SHARED_DIR}/data")
  message(STATUS "cfid tests: the larger data sets from ${CFID_SHARED_DIR}/data")
else()
  message(STATUS "cfid tests: no ${CFID_SHARED_DIR}/data: the tests of the larger data sets "
                 "will be reported skipped (-DCFID_SHARED_DIR=DIR to point at them)")
endif()
set(CFID_TEST_ENV "CFID_SOURCE_DIR=${CMAKE_SOURCE_DIR};CFID_BUILD_DIR=${CMAKE_BINARY_DIR};CFID_BIN=${CMAKE_BINARY_DIR}/bin;CFID_SHARED_DIR=${CFID_SHARED_DIR}")
target_link_libraries(cfid_catch_main PUBLIC Catch2::Catch2)

function(cfid_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:cfid_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name} ${T_ARGS} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
    ENVIRONMENT "${CFID_TEST_ENV}")
endfunction()

# The test cases of a Catch2 binary tagged TAG (hidden, "[.shared]"), as a test of their own
# that needs the larger data sets: they end the process with 77 when those are absent
# (tests/support/test_paths.h shared_data_or_skip), which CTest reports as skipped.
#   cfid_shared_test(NAME BINARY TAG [TIMEOUT s])
function(cfid_shared_test name binary tag)
  cmake_parse_arguments(T "" "TIMEOUT" "" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_test(NAME ${name} COMMAND ${binary} "${tag}" WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "unit;shared"
    SKIP_RETURN_CODE 77 ENVIRONMENT "${CFID_TEST_ENV}")
endfunction()

# A test that is a script (bash or python) driving the built binaries.
#   cfid_script_test(NAME COMMAND cmd args... [TIMEOUT s] [LABELS ...])
function(cfid_script_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "COMMAND;LABELS" ${ARGN})
  add_test(NAME ${name} COMMAND ${T_COMMAND} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if(NOT T_LABELS)
    set(T_LABELS process)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
    ENVIRONMENT "${CFID_TEST_ENV}")
endfunction()

# Every test folder is added when it has a CMakeLists.txt (each area owns its own).
file(GLOB_RECURSE CFID_TEST_LISTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
# A downstream project that a test builds against the installed tree is a project of its own.
list(FILTER CFID_TEST_LISTS EXCLUDE REGEX "/downstream/")
foreach(list_file ${CFID_TEST_LISTS})
  get_filename_component(dir ${list_file} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
