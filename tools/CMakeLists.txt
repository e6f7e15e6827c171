# The `cfid` command line: a dispatcher plus one cmd_*.cc per subcommand (each area adds its
# own files; they register themselves), and the options identify and eval share.
file(GLOB CFID_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(cfid cfid_main.cc identify_options.cc data_dir.cc ${CFID_COMMAND_SOURCES})
target_link_libraries(cfid PRIVATE cfid_all)

# Where an installed `cfid` finds its data (share/cfid: tools/plot_identify.py), relative to
# its own folder, so that the installed tree can move (tools/data_dir.cc).
file(RELATIVE_PATH CFID_BIN_TO_DATA ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/cfid)
target_compile_definitions(cfid PRIVATE CFID_BIN_TO_DATA="${CFID_BIN_TO_DATA}")

# lcm-spy launcher (Debian's fails on Java 17): one next to the build's binaries with the
# build's types jar, one for the installed tree with the jar of its own prefix.
set(CFID_SPY_TYPES_JAR ${CMAKE_BINARY_DIR}/share/java/cfid_lcmtypes.jar)
set(CFID_SPY_MISSING_HINT "it needs a JDK and LCM's jar (scripts/setup.sh installs them and builds it)")
configure_file(lcm-spy.in ${CMAKE_BINARY_DIR}/bin/lcm-spy @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
file(RELATIVE_PATH CFID_BIN_TO_JAVA ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/java)
set(CFID_SPY_TYPES_JAR "$(dirname \"$(readlink -f \"$0\")\")/${CFID_BIN_TO_JAVA}/cfid_lcmtypes.jar")
set(CFID_SPY_MISSING_HINT "the installation is incomplete (reinstall cfid)")
configure_file(lcm-spy.in ${CMAKE_CURRENT_BINARY_DIR}/installed/lcm-spy @ONLY)
