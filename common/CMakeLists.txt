find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(cfid_common ${CFID_PUBLIC_LIBRARY_TYPE}
  atomic_file.cc
  demo_csv.cc
  demand.cc
  realtime.cc
  sha256.cc
  yaml_params.cc)
target_link_libraries(cfid_common PUBLIC yaml-cpp Eigen3::Eigen Threads::Threads PRIVATE OpenSSL::Crypto)
target_link_libraries(cfid_all INTERFACE cfid_common cfid_lcmtypes)

add_subdirectory(cli)
