# The `cfid` command line and the tools around it (tools/lcm-spy).
cfid_script_test(tools_test_identify COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_identify.sh
                 TIMEOUT 300 LABELS process)
cfid_script_test(tools_test_lcm_spy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_spy.sh
                 TIMEOUT 180 LABELS process)
# Accuracy in small sets with the shipped config (77: the physics sets are absent, skipped).
cfid_script_test(tools_test_accuracy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_accuracy.sh
                 TIMEOUT 600 LABELS chain)
set_tests_properties(tools_test_accuracy tools_test_identify tools_test_lcm_spy PROPERTIES SKIP_RETURN_CODE 77)
cfid_script_test(tools_test_motion COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_motion.sh
                 TIMEOUT 300 LABELS process)
# cfid-bench-estimator-latency's start-up: a slow-loading and a dead estimator (issue 13).
cfid_script_test(tools_test_bench_latency_start COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_latency_start.sh
                 TIMEOUT 180 LABELS process)
