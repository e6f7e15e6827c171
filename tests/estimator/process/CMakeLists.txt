# The cfid-estimator process: ring and doorbell, the core over memq://, and whole processes
# talking LCM over udpm (ttl 0, a port per test).
cfid_test(process_test_spsc_ring SOURCES test_spsc_ring.cc LIBS cfid_process TIMEOUT 60)
cfid_test(process_test_seq_gap_counter SOURCES test_seq_gap_counter.cc LIBS cfid_process TIMEOUT 60)
cfid_test(process_test_step_time_stats SOURCES test_step_time_stats.cc LIBS cfid_process TIMEOUT 60)
cfid_test(process_test_estimator_memq SOURCES test_estimator_memq.cc LIBS cfid_process cfid_simulate cfid_cli cfid_estimator_config TIMEOUT 120)
cfid_test(process_test_estimator_process SOURCES test_estimator_process.cc
          LIBS cfid_process cfid_simulate LABELS process TIMEOUT 180)
add_dependencies(process_test_estimator_process cfid-estimator)
cfid_test(process_test_no_allocation SOURCES test_no_allocation.cc LIBS cfid_process cfid_simulate TIMEOUT 180)
