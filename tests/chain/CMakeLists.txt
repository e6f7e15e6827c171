# Whole-chain tests: real processes over LCM (udpm, ttl 0, ports of their own).
cfid_script_test(chain_test_2d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_2d.sh TIMEOUT 240 LABELS chain)
cfid_script_test(chain_test_3d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_3d.sh TIMEOUT 900 LABELS chain)
# The 3D model comes from the build's cache, built by filter_test_bundled_block_corner_3d.
set_tests_properties(chain_test_3d PROPERTIES FIXTURES_REQUIRED model_block_corner_3d)

# Record and replay, and the chain's faults (tests/chain/test_chain_replay.sh,
# test_chain_faults.sh SCENARIO PORT): real processes over udpm (ttl 0), each on its own port.
cfid_script_test(chain_test_replay COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_replay.sh 7682 7683 TIMEOUT 180 LABELS chain)
cfid_script_test(chain_fault_driver_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_faults.sh driver-restart 7684 TIMEOUT 180 LABELS chain)
cfid_script_test(chain_fault_exporter_kill COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_faults.sh exporter-kill 7685 TIMEOUT 180 LABELS chain)
cfid_script_test(chain_fault_malformed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_faults.sh malformed 7686 TIMEOUT 180 LABELS chain)
cfid_script_test(chain_fault_foreign_model COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_faults.sh foreign-model 7687 TIMEOUT 180 LABELS chain)
# The restarted driver resuming in contact at once: the estimator gives its decoder a
# no-contact sample at the dead time, and the plan lists it in the step's `gaps`.
cfid_script_test(chain_fault_driver_restart_in_contact COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_faults.sh driver-restart-in-contact 7689 TIMEOUT 180 LABELS chain)
# Messages every receiver must refuse, of every cfid type, on every channel each process
# listens to, during a demonstration (tests/chain/test_chain_fuzz.sh, chain_lcm.py fuzz).
cfid_script_test(chain_fuzz_every_process COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_fuzz.sh 7692 TIMEOUT 120 LABELS chain)
cfid_script_test(chain_test_motion COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_motion.sh 7693 7694 TIMEOUT 240 LABELS chain)
# The exporter loses nothing (tests/chain/test_chain_exporter.sh SCENARIO PORT): a long
# end_after_s, a crashed estimator, a restarted exporter.
cfid_script_test(chain_exporter_end_after_long COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_exporter.sh end-after-long 7701 TIMEOUT 180 LABELS chain)
cfid_script_test(chain_exporter_estimator_crash COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_exporter.sh estimator-crash 7702 TIMEOUT 180 LABELS chain)
cfid_script_test(chain_exporter_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_exporter.sh exporter-restart 7703 TIMEOUT 180 LABELS chain)
cfid_script_test(chain_exporter_disk_full COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_exporter.sh disk-full 7705 TIMEOUT 180 LABELS chain)
set_tests_properties(chain_exporter_disk_full PROPERTIES SKIP_RETURN_CODE 77)
# cfid-monitor following a replayed execution (tests/chain/test_chain_monitor.sh SCENARIO PORT):
# the plan's own demonstration (every step in order, never "left", malformed messages and
# bad flags refused) and a deviating one ("left" at step 1).
cfid_script_test(chain_monitor_follow COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_monitor.sh follow 7731 TIMEOUT 120 LABELS chain)
cfid_script_test(chain_monitor_deviate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_monitor.sh deviate 7732 TIMEOUT 120 LABELS chain)
