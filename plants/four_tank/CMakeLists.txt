gainsched_add_plugin(four_tank KIND plant SOURCES four_tank.cpp)
