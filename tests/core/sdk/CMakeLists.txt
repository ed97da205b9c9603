# What plants, controllers and optimizers build on (core/src/sdk).
gainsched_add_test(plant_derivatives_test SOURCES plant_derivatives_test.cpp)
gainsched_add_test(search_box_test SOURCES search_box_test.cpp)
