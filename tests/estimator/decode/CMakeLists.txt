# Decoder, plan file and metrics tests; the fixed-lag allocation test interposes malloc, so each
# test_*.cc is its own binary.
file(GLOB CFID_DECODE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(src ${CFID_DECODE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  cfid_test(decode_${name} SOURCES ${src} LIBS cfid_decode cfid_filter cfid_model cfid_simulate TIMEOUT 300)
endforeach()
# The offline commands end to end (tests/tools/test_identify.sh; registered here so that the
# decode area owns its registration).
cfid_script_test(tools_test_identify COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/test_identify.sh
                 TIMEOUT 300 LABELS process)
