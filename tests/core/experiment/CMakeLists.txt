gainsched_add_test(config_test SOURCES config_test.cpp)
gainsched_add_test(config_loading_test SOURCES config_loading_test.cpp)
gainsched_add_test(experiment_errors_test SOURCES experiment_errors_test.cpp)
gainsched_add_test(fuzz_regressions_test SOURCES fuzz_regressions_test.cpp)
gainsched_add_test(experiment_limits_test SOURCES experiment_limits_test.cpp)
# One plugin of tests/support/plugins: the plant named by its settings.
add_dependencies(experiment_limits_test test_plugin_named_by_settings_plant)
target_compile_definitions(experiment_limits_test PRIVATE
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}")
