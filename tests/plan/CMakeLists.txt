# The plan format: round trip, reader errors, the gaps of a step (make_plan builds the plans).
cfid_test(plan_test_plan_file SOURCES test_plan_file.cc LIBS cfid_plan cfid_planner_export cfid_filter)
# The guard API (plan/guard.h): a hand-made friction cone, NNLS distances, inline vs model
# guards, bad input, no allocation per check.
cfid_test(plan_test_guard SOURCES test_guard.cc LIBS cfid_plan cfid_planner_export cfid_filter)
