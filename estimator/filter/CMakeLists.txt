# cfid_filter: the particle filter and the exact reference filter over a const Model
# (no I/O, no allocation per step).
file(GLOB CFID_FILTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cfid_filter ${CFID_PUBLIC_LIBRARY_TYPE} ${CFID_FILTER_SOURCES})
target_link_libraries(cfid_filter PUBLIC cfid_model cfid_common Eigen3::Eigen PRIVATE yaml-cpp)
target_link_libraries(cfid_all INTERFACE cfid_filter)
# The blocked facet kernel is bit-equal to the row-by-row one (tests/estimator/filter/
# test_facet_blocks.cc) only if neither is contracted into fused multiply-adds.
set_source_files_properties(facet_kernels.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
