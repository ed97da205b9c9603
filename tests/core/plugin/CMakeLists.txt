# The loader; bad plugin files, look-ups and the crash report; the checks on what plugins hand
# the engine; a plugin that throws mid-episode. All on the misbehaving plugins of
# tests/support/plugins.
gainsched_add_test(plugin_loader_test SOURCES plugin_loader_test.cpp TEST_PLUGINS)
gainsched_add_test(plugin_file_test SOURCES plugin_file_test.cpp TEST_PLUGINS)
gainsched_add_test(plugin_contract_test SOURCES plugin_contract_test.cpp TEST_PLUGINS)
gainsched_add_test(plugin_fault_test SOURCES plugin_fault_test.cpp TEST_PLUGINS)
