gainsched_add_plugin(van_de_vusse KIND plant SOURCES van_de_vusse.cpp)
