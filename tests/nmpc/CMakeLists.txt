gainsched_add_test(nmpc_test SOURCES nmpc_test.cpp)
