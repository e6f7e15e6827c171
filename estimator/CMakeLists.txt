# The contact model (offline), the filter and decoders (no I/O), the estimator config, the
# offline pipeline, the simulator, and the cfid-estimator process.
add_subdirectory(model)
add_subdirectory(filter)
add_subdirectory(decode)
add_subdirectory(config)
add_subdirectory(offline)
add_subdirectory(simulate)
add_subdirectory(process)
