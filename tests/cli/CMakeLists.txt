# The gainsched command line (core/cli), run as a user would.
gainsched_add_test(cli_test SOURCES cli_test.cpp)
gainsched_add_test(plot_option_test SOURCES plot_option_test.cpp)
gainsched_add_test(output_folder_test SOURCES output_folder_test.cpp)
# `gainsched design` and `gainsched analyze operating-points` end to end (the design itself,
# core/src/design, is tested in tests/core/design).
gainsched_add_test(design_command_test SOURCES design_command_test.cpp)
gainsched_add_test(design_export_test SOURCES design_export_test.cpp)
gainsched_add_test(linear_analysis_command_test SOURCES linear_analysis_command_test.cpp)
