# cfid-monitor's rules (progress_tracker.h) on the hand-made 2D corner model, and its message
# handling (monitor.h) on malformed bytes. The processes: tests/chain/test_chain_monitor.sh.
cfid_test(monitor_test_progress SOURCES test_progress_tracker.cc LIBS cfid_monitor cfid_planner_export cfid_filter)
