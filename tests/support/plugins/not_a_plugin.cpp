// A shared library that is not a gainsched plugin.
extern "C" __attribute__((visibility("default"))) int not_a_plugin_answer() { return 42; }
