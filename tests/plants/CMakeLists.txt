# Physics tests of the plant plugins in plants/: each loads its plugin from the build tree.
foreach(plant first_order cstr_seborg four_tank multistage_extraction)
  gainsched_add_test(${plant}_test SOURCES ${plant}_test.cpp)
endforeach()
gainsched_add_test(plant_derivatives_test SOURCES plant_derivatives_test.cpp)
# The Van de Vusse reactor: its steady state, balances and the maximum of cB (plants/van_de_vusse).
gainsched_add_test(van_de_vusse_test SOURCES van_de_vusse_test.cpp)
