# The demonstration simulator: library properties, and the `cfid simulate` command.
# cfid_drivers: the driver's wrench adjoint checks the simulator's grip error.
cfid_test(simulate_test_simulate SOURCES test_simulate.cc LIBS cfid_simulate cfid_model cfid_drivers fcl cfid_octomap Qhull::qhull_r)
cfid_test(simulate_test_cmd_simulate SOURCES test_cmd_simulate.cc LIBS cfid_simulate TIMEOUT 120)
add_dependencies(simulate_test_cmd_simulate cfid)
