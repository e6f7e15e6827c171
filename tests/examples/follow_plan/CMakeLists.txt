# examples/follow_plan run on a plan of the bundled 2D demonstration (test_follow_plan.sh).
cfid_script_test(examples_test_follow_plan COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_follow_plan.sh TIMEOUT 120 LABELS unit)
