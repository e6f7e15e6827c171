# Benchmark commands: each bench_*.cc is one executable in build/bin/ that prints figures
# (medians, p99, ratios). They are not tests: nothing here is timed in CTest.
file(GLOB CFID_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cc)
foreach(src ${CFID_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  string(REPLACE "_" "-" exe "cfid-${name}")
  add_executable(${exe} ${src})
  target_link_libraries(${exe} PRIVATE cfid_all)
endforeach()
