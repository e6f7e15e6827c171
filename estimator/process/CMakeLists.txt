# cfid_process: the cfid-estimator process core (LCM receive thread, SPSC ring, filter thread,
# publisher thread); cfid-estimator: its executable (build/bin).
add_library(cfid_process estimator.cc doorbell.cc process_params.cc seq_gap_counter.cc step_time_stats.cc)
target_link_libraries(cfid_process PUBLIC cfid_decode cfid_filter cfid_model cfid_common cfid_lcmtypes cfid_wire_check Threads::Threads)
target_link_libraries(cfid_all INTERFACE cfid_process)

add_executable(cfid-estimator main.cc)
target_link_libraries(cfid-estimator PRIVATE cfid_process cfid_estimator_config cfid_cli)
