gainsched_add_plugin(pso KIND optimizer SOURCES pso.cpp)
