# Runs the input-free plant of tests/support/plugins.
gainsched_add_test(open_loop_test SOURCES open_loop_test.cpp TEST_PLUGINS)
