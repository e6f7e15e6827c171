# The plan format: round trip, reader errors, the gaps of a step (make_plan builds the plans).
cfid_test(plan_test_plan_file SOURCES test_plan_file.cc LIBS cfid_plan cfid_planner_export cfid_filter)
