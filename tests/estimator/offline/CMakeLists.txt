# The offline pipeline: demonstrations from LCM logs, the config's sections, the grip estimate
# and what it buys.
file(GLOB CFID_OFFLINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(src ${CFID_OFFLINE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  cfid_test(offline_${name} SOURCES ${src} LIBS cfid_offline cfid_estimator_config cfid_filter cfid_model cfid_simulate cfid_lcmtypes TIMEOUT 300)
endforeach()
