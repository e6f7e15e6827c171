# The `cfid` command line and the tools around it (tools/lcm-spy).
cfid_script_test(tools_test_identify COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_identify.sh
                 TIMEOUT 300 LABELS process)
cfid_script_test(tools_test_lcm_spy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_spy.sh
                 TIMEOUT 180 LABELS process)
