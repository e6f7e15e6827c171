# cfid_cli: what the main of every program shares: the option parser, the exit-code shell
# (run_guarded) and the process plumbing (stop signals, the LCM URL).
add_library(cfid_cli args.cc lcm_url.cc process_main.cc)
target_link_libraries(cfid_cli PUBLIC cfid_common)
target_link_libraries(cfid_all INTERFACE cfid_cli)
