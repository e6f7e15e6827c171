# The `cfid` command line and the tools around it (tools/lcm-spy).
cfid_script_test(tools_test_identify COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_identify.sh
                 TIMEOUT 300 LABELS process)
cfid_script_test(tools_test_lcm_spy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_spy.sh
                 TIMEOUT 180 LABELS process)
# Accuracy in small sets with the shipped config: the larger physics sets (77, skipped, when
# they are absent) and simulated demonstrations of the step task.
cfid_script_test(tools_test_accuracy_physics COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_accuracy.sh physics
                 TIMEOUT 600 LABELS "chain;shared")
cfid_script_test(tools_test_accuracy_step COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_accuracy.sh step
                 TIMEOUT 600 LABELS chain)
set_tests_properties(tools_test_accuracy_physics tools_test_identify tools_test_lcm_spy PROPERTIES SKIP_RETURN_CODE 77)
cfid_script_test(tools_test_motion COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_motion.sh
                 TIMEOUT 300 LABELS process)
# cfid-bench-estimator-latency's start-up: a slow-loading and a dead estimator (issue 13).
cfid_script_test(tools_test_bench_latency_start COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_latency_start.sh
                 TIMEOUT 180 LABELS process)
