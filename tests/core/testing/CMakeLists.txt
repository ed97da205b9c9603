# The plant conformance kit (core/include/gainsched/testing/plant_conformance.hpp): its own
# checks, on plants made to break each of them. tests/plants runs every shipped plant through it.
gainsched_add_test(plant_conformance_kit_test SOURCES plant_conformance_kit_test.cpp)
