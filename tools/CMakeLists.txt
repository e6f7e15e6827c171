# The `cfid` command line: a dispatcher plus one cmd_*.cc per subcommand (each area adds its
# own files; they register themselves), and the options identify and eval share.
file(GLOB CFID_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(cfid cfid_main.cc identify_options.cc ${CFID_COMMAND_SOURCES})
target_link_libraries(cfid PRIVATE cfid_all)

# lcm-spy launcher (Debian's fails on Java 17): copied next to the binaries.
configure_file(lcm-spy.in ${CMAKE_BINARY_DIR}/bin/lcm-spy @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
