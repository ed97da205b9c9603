gainsched_add_test(cli_test SOURCES cli_test.cpp)
gainsched_add_test(plot_option_test SOURCES plot_option_test.cpp)
