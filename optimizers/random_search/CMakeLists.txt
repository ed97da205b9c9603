gainsched_add_plugin(random_search KIND optimizer SOURCES random_search.cpp)
