# Whole-chain tests: real processes over LCM (udpm, ttl 0, ports of their own).
cfid_script_test(chain_test_2d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_2d.sh TIMEOUT 240 LABELS chain)
cfid_script_test(chain_test_3d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_chain_3d.sh TIMEOUT 480 LABELS chain)
