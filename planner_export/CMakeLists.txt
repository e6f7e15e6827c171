# cfid_planner_export: plans from CF_PATH (live or from a log), plan checks; cfid-exporter.
add_library(cfid_planner_export exporter.cc lcm_log_export.cc)
target_link_libraries(cfid_planner_export PUBLIC cfid_decode cfid_model cfid_common cfid_lcmtypes)
target_link_libraries(cfid_all INTERFACE cfid_planner_export)

add_executable(cfid-exporter exporter_main.cc)
target_link_libraries(cfid-exporter PRIVATE cfid_planner_export cfid_tools_args)
