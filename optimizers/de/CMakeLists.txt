gainsched_add_plugin(de KIND optimizer SOURCES de.cpp)
