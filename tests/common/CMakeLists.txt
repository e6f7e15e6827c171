# The LCM URL check every process makes (common/cli/lcm_url.h), and the processes refusing a
# URL that leaves the host.
cfid_test(cli_test_lcm_url SOURCES test_lcm_url.cc LIBS cfid_cli)
cfid_script_test(cli_test_network_refused COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_network_refused.sh)
