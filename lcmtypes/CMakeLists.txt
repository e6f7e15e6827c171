# The LCM wire types: C++ headers and, when a JDK is there, a Java jar (for lcm-spy), generated
# at build time.
file(GLOB CFID_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(LCM_CPP_DIR ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(LCM_JAVA_DIR ${CMAKE_CURRENT_BINARY_DIR}/java)
set(CFID_LCM_HEADERS "")
set(CFID_LCM_JAVA "")
foreach(lcm_file ${CFID_LCM_TYPES})
  get_filename_component(base ${lcm_file} NAME_WE)
  string(REGEX REPLACE "^cfid_" "" short ${base})
  list(APPEND CFID_LCM_HEADERS ${LCM_CPP_DIR}/cfid/${short}.hpp)
  list(APPEND CFID_LCM_JAVA ${LCM_JAVA_DIR}/cfid/${short}.java)
endforeach()

add_custom_command(
  OUTPUT ${CFID_LCM_HEADERS}
  COMMAND ${LCM_GEN} --cpp --cpp-std=c++11 --cpp-hpath ${LCM_CPP_DIR} ${CFID_LCM_TYPES}
  DEPENDS ${CFID_LCM_TYPES}
  COMMENT "lcm-gen: C++ types")
add_custom_command(
  OUTPUT ${CFID_LCM_JAVA}
  COMMAND ${LCM_GEN} --java --jpath ${LCM_JAVA_DIR} ${CFID_LCM_TYPES}
  DEPENDS ${CFID_LCM_TYPES}
  COMMENT "lcm-gen: Java types")

if(CFID_TYPES_JAR_ENABLED)
  set(CFID_TYPES_JAR ${CMAKE_BINARY_DIR}/share/java/cfid_lcmtypes.jar)
  add_custom_command(
    OUTPUT ${CFID_TYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes ${CMAKE_BINARY_DIR}/share/java
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${CFID_LCM_JAVA}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${CFID_TYPES_JAR} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
    DEPENDS ${CFID_LCM_JAVA}
    COMMENT "javac + jar: ${CFID_TYPES_JAR}")
  add_custom_target(cfid_lcmtypes_jar ALL DEPENDS ${CFID_TYPES_JAR})
endif()

add_custom_target(cfid_lcmtypes_gen DEPENDS ${CFID_LCM_HEADERS})

add_library(cfid_lcmtypes INTERFACE)
add_dependencies(cfid_lcmtypes cfid_lcmtypes_gen)
target_include_directories(cfid_lcmtypes INTERFACE $<BUILD_INTERFACE:${LCM_CPP_DIR}>)
# The generated headers' folder, which cmake/install.cmake installs.
set(CFID_LCM_CPP_DIR ${LCM_CPP_DIR} PARENT_SCOPE)
target_link_libraries(cfid_lcmtypes INTERFACE PkgConfig::LCM)
# LCM 1.3.1's lcm_coretypes.h decodes doubles through an (int64_t*) cast: with -O2 and strict
# aliasing, GCC drops the stores and decoded doubles read as 0. Everything that includes the
# generated headers must be compiled without strict aliasing.
target_compile_options(cfid_lcmtypes INTERFACE -fno-strict-aliasing)

# cfid_wire_check: the bounded pre-decode check of every type (wire_check.h), which every
# process and command runs on what it receives before the generated decoder sees it.
add_library(cfid_wire_check ${CFID_PUBLIC_LIBRARY_TYPE} wire_check.cc)
target_include_directories(cfid_wire_check PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_link_libraries(cfid_wire_check PUBLIC cfid_lcmtypes)
target_link_libraries(cfid_all INTERFACE cfid_wire_check)
