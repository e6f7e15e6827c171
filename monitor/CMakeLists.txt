# cfid_monitor: following the execution of a plan (progress_tracker.h: the step-advance and
# leave rules; monitor.h: FT_WRENCH and CF_BELIEF in, CF_PROGRESS out), and cfid-monitor.
add_library(cfid_monitor progress_tracker.cc monitor.cc)
target_link_libraries(cfid_monitor PUBLIC cfid_plan cfid_model cfid_common cfid_lcmtypes cfid_wire_check)
target_link_libraries(cfid_all INTERFACE cfid_monitor)

add_executable(cfid-monitor monitor_main.cc)
target_link_libraries(cfid-monitor PRIVATE cfid_monitor cfid_cli)
