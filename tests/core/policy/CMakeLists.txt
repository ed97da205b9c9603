gainsched_add_test(pid_law_test SOURCES pid_law_test.cpp)
gainsched_add_test(network_test SOURCES network_test.cpp)
