# cfid_estimator_config: config/estimator.yaml read and checked in full (filter:, decoder:),
# for cfid-estimator and the offline commands alike.
add_library(cfid_estimator_config estimator_config.cc)
target_link_libraries(cfid_estimator_config PUBLIC cfid_filter cfid_decode cfid_common PRIVATE yaml-cpp)
target_link_libraries(cfid_all INTERFACE cfid_estimator_config)
