gainsched_add_plugin(cstr_seborg KIND plant SOURCES cstr_seborg.cpp)
