# Decoder and metrics tests; the fixed-lag allocation test interposes malloc, so each test_*.cc
# is its own binary.
file(GLOB CFID_DECODE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(src ${CFID_DECODE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  cfid_test(decode_${name} SOURCES ${src} LIBS cfid_decode cfid_offline cfid_filter cfid_model cfid_simulate TIMEOUT 300)
endforeach()
