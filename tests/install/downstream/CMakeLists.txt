# A downstream project built against an installed cfid only (tests/install/test_install.sh):
# an executor's plan reader, linking cfid::plan alone, and an LCM round trip with
# cfid::lcmtypes and cfid::wire_check.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<cfid's prefix> && cmake --build build
cmake_minimum_required(VERSION 3.18)
project(cfid_downstream LANGUAGES CXX)

find_package(cfid 0.1 CONFIG REQUIRED COMPONENTS plan lcmtypes)
if(NOT TARGET cfid::filter)
  message(FATAL_ERROR "the cfid package has no cfid::filter")
endif()

add_executable(plan_steps plan_steps.cc)
target_link_libraries(plan_steps PRIVATE cfid::plan)
target_compile_features(plan_steps PRIVATE cxx_std_17)

add_executable(wire_roundtrip wire_roundtrip.cc)
target_link_libraries(wire_roundtrip PRIVATE cfid::wire_check)
target_compile_features(wire_roundtrip PRIVATE cxx_std_17)
