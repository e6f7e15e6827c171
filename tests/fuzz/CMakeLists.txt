# libFuzzer harnesses, one per parser of outside data (README "Fuzzing"). In the normal build
# this folder only registers the smoke test, which builds the harnesses with clang in a build
# directory of its own (build-fuzz-smoke/) and runs each for a few seconds on its corpus. Its
# timeout covers a clang build of the libraries from scratch on a loaded 2-core machine
# (about 9 minutes at load 10; docs/results.md "Fuzzing").
if(NOT CFID_FUZZ)
  cfid_script_test(fuzz_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh
                   TIMEOUT 1200 LABELS fuzz)
  set_tests_properties(fuzz_smoke PROPERTIES SKIP_RETURN_CODE 77)
  return()
endif()

# cfid_fuzz(NAME LIBS ...): tests/fuzz/NAME.cc into bin/fuzz/NAME; corpus/NAME/ is its seeds.
add_custom_target(cfid_fuzz_all)
function(cfid_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE CFID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(cfid_fuzz_all ${name})
endfunction()

cfid_fuzz(fuzz_demo_csv LIBS cfid_common)
cfid_fuzz(fuzz_task LIBS cfid_model)
cfid_fuzz(fuzz_mesh LIBS cfid_model)
cfid_fuzz(fuzz_model_file LIBS cfid_model cfid_common)
cfid_fuzz(fuzz_plan LIBS cfid_plan cfid_model)
cfid_fuzz(fuzz_params LIBS cfid_drivers cfid_estimator_config cfid_process cfid_planner_export)
cfid_fuzz(fuzz_slcan LIBS cfid_drivers)
cfid_fuzz(fuzz_candump LIBS cfid_drivers)
cfid_fuzz(fuzz_netcan LIBS cfid_drivers)
cfid_fuzz(fuzz_rdt LIBS cfid_drivers)
cfid_fuzz(fuzz_lcm LIBS cfid_planner_export cfid_wire_check cfid_model)
cfid_fuzz(fuzz_monitor LIBS cfid_monitor cfid_planner_export cfid_model)

# The generator of the corpora's generated seeds (make_seeds.cc); not a harness.
add_executable(make_seeds make_seeds.cc)
target_link_libraries(make_seeds PRIVATE cfid_planner_export cfid_drivers cfid_model)
target_compile_definitions(make_seeds PRIVATE CFID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
