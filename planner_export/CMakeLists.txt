# cfid_planner_export: plans from decoded steps (make_plan) and from CF_PATH, live
# (cfid-exporter) or from a log (`cfid export`).
add_library(cfid_planner_export exporter.cc lcm_log_export.cc make_plan.cc)
target_link_libraries(cfid_planner_export PUBLIC cfid_plan cfid_decode cfid_model cfid_common cfid_lcmtypes cfid_wire_check)
target_link_libraries(cfid_all INTERFACE cfid_planner_export)

add_executable(cfid-exporter exporter_main.cc)
target_link_libraries(cfid-exporter PRIVATE cfid_planner_export cfid_cli)
