# The F/T driver: transports (SocketCAN, slcan, sim, candump replay), the ATI
# Net CAN OEM protocol, compensation (bias, payload, inertia, frames, Ceres payload
# identification) and the process cfid-ft-driver.
add_library(cfid_drivers
  transport/transport.cc
  transport/slcan.cc
  transport/socketcan.cc
  transport/candump.cc
  sensor/ati_netcan.cc
  sensor/ati_rdt.cc
  sensor/sim_sensor.cc
  compensation/frames.cc
  compensation/compensator.cc
  compensation/payload_identification.cc
  compensation/static_poses.cc
  process/driver_params.cc
  process/ft_driver.cc)
target_link_libraries(cfid_drivers PUBLIC cfid_common cfid_lcmtypes cfid_wire_check Eigen3::Eigen Ceres::ceres)
target_link_libraries(cfid_all INTERFACE cfid_drivers)

add_executable(cfid-ft-driver process/main.cc)
target_link_libraries(cfid-ft-driver PRIVATE cfid_drivers cfid_cli)
