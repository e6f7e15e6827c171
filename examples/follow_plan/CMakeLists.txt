# A plan's guards followed through a demonstration (follow_plan.cc). Builds in cfid's tree
# (add_subdirectory) and, on its own, against an installed cfid (find_package).
cmake_minimum_required(VERSION 3.16)
project(cfid_example_follow_plan CXX)
if(TARGET cfid_plan)
  set(CFID_PLAN_TARGET cfid_plan)
else()
  find_package(cfid CONFIG REQUIRED)
  set(CFID_PLAN_TARGET cfid::plan)
endif()
add_executable(follow_plan follow_plan.cc)
target_compile_features(follow_plan PRIVATE cxx_std_17)
target_link_libraries(follow_plan PRIVATE ${CFID_PLAN_TARGET})
# Beside its CMakeLists in the build, not among cfid's programs in bin/.
set_target_properties(follow_plan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
