# cfid_decode: sequence decoders (paper, Viterbi, fixed-lag), the trellis, evaluation metrics.
file(GLOB CFID_DECODE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cfid_decode ${CFID_DECODE_SOURCES})
target_link_libraries(cfid_decode PUBLIC cfid_model cfid_common cfid_lcmtypes Eigen3::Eigen PRIVATE yaml-cpp)
target_link_libraries(cfid_all INTERFACE cfid_decode)
