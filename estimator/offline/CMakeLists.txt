# cfid_offline: the offline pipeline of `cfid identify` and `cfid eval`: demonstrations read
# from CSV or LCM logs, the model and config set up, the filter run over a whole demonstration,
# the grip estimated and corrected, folders of labelled demonstrations scored, the plot table.
file(GLOB CFID_OFFLINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cfid_offline ${CFID_OFFLINE_SOURCES})
target_link_libraries(cfid_offline
  PUBLIC cfid_filter cfid_decode cfid_model cfid_common Eigen3::Eigen
  PRIVATE cfid_estimator_config cfid_lcmtypes cfid_wire_check)
target_link_libraries(cfid_all INTERFACE cfid_offline)
