# cfid_simulate: demonstrations through a CF sequence, drawn from a Model's wrench spaces
# (`cfid simulate`, and the tests of everything downstream).
add_library(cfid_simulate sim_params.cc sequence.cc walker.cc simulate.cc truth_file.cc motion.cc)
target_link_libraries(cfid_simulate PUBLIC cfid_model cfid_common Eigen3::Eigen PRIVATE yaml-cpp)
target_link_libraries(cfid_all INTERFACE cfid_simulate)
