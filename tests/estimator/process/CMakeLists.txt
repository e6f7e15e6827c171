# The cfid-estimator process: ring and doorbell, the core over memq://, and whole processes
# talking LCM over udpm (ttl 0, a port per test).
cfid_test(process_test_spsc_ring SOURCES test_spsc_ring.cc LIBS cfid_process TIMEOUT 60)
cfid_test(process_test_estimator_memq SOURCES test_estimator_memq.cc LIBS cfid_process cfid_simulate TIMEOUT 120)
