gainsched_add_plugin(cstr KIND plant SOURCES cstr.cpp)
