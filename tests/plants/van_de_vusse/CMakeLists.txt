# The Van de Vusse reactor: its steady state, balances and the maximum of cB (plants/van_de_vusse).
gainsched_add_test(van_de_vusse_test SOURCES van_de_vusse_test.cpp)
