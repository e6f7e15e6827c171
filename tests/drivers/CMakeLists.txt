# Tests of the F/T driver.
cfid_test(test_drivers_ati_netcan SOURCES test_ati_netcan.cc LIBS cfid_drivers)
cfid_test(test_drivers_slcan SOURCES test_slcan.cc LIBS cfid_drivers)
cfid_test(test_drivers_socketcan SOURCES test_socketcan.cc LIBS cfid_drivers)
cfid_test(test_drivers_compensation SOURCES test_compensation.cc LIBS cfid_drivers)
cfid_test(test_drivers_payload_id SOURCES test_payload_identification.cc LIBS cfid_drivers)
cfid_test(test_drivers_params SOURCES test_driver_params.cc LIBS cfid_drivers)
cfid_test(test_drivers_ft_driver SOURCES test_ft_driver.cc LIBS cfid_drivers)

# Listens on LCM and prints FT_WRENCH / FT_STATUS as text: the python peers' eyes.
add_executable(cfid-test-ft-listen ft_listen.cc)
target_link_libraries(cfid-test-ft-listen PRIVATE cfid_lcmtypes)
set_target_properties(cfid-test-ft-listen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Whole processes: python-can's slcan bus on a pty emulating the sensor; the process's
# exit, signal and config behaviour; ft-calibrate on a synthetic log.
set(CFID_VENV_PYTHON ${CMAKE_SOURCE_DIR}/.venv/bin/python)
cfid_script_test(test_drivers_slcan_peer
  COMMAND ${CFID_VENV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/slcan_peer_test.py
  TIMEOUT 120)
cfid_script_test(test_drivers_process
  COMMAND ${CFID_VENV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/process_test.py
  TIMEOUT 120)
cfid_test(test_drivers_ft_calibrate SOURCES test_ft_calibrate.cc LIBS cfid_drivers)
cfid_script_test(test_drivers_rdt_peer
  COMMAND ${CFID_VENV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/rdt_peer_test.py
  TIMEOUT 60)
