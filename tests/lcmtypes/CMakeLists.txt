# The bounded pre-decode check of every LCM type (lcmtypes/wire_check.h).
cfid_test(lcmtypes_test_wire_check SOURCES test_wire_check.cc LIBS cfid_wire_check)
