# Tests mirror the source folders. Unit tests are Catch2 v2 binaries registered with CTest;
# tests of whole processes start real processes talking LCM over udpm (ttl 0).
#
#   cfid_test(NAME SOURCES a.cc b.cc LIBS cfid_model ... [LABELS unit] [TIMEOUT 120])
# builds tests/<...>/NAME from SOURCES plus the shared Catch2 main and registers it.
add_library(cfid_catch_main OBJECT catch_main.cc)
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
    ENVIRONMENT "CFID_SOURCE_DIR=${CMAKE_SOURCE_DIR};CFID_BUILD_DIR=${CMAKE_BINARY_DIR};CFID_SHARED_DIR=${CMAKE_SOURCE_DIR}/../shared")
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
    ENVIRONMENT "CFID_SOURCE_DIR=${CMAKE_SOURCE_DIR};CFID_BUILD_DIR=${CMAKE_BINARY_DIR};CFID_BIN=${CMAKE_BINARY_DIR}/bin;CFID_SHARED_DIR=${CMAKE_SOURCE_DIR}/../shared")
endfunction()

# Every test folder is added when it has a CMakeLists.txt (each area owns its own).
file(GLOB_RECURSE CFID_TEST_LISTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
# A downstream project that a test builds against the installed tree is a project of its own.
list(FILTER CFID_TEST_LISTS EXCLUDE REGEX "/downstream/")
foreach(list_file ${CFID_TEST_LISTS})
  get_filename_component(dir ${list_file} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
