# The plant conformance kit (core/include/gainsched/testing/plant_conformance.hpp): its own
# checks first, then every plant shipped in plants/ through it.
# examples/custom_plant is not built in this tree; tests/install runs the installed kit over it,
# built against an installed gainsched.
include(GainschedConformance)

gainsched_add_test(plant_conformance_kit_test SOURCES plant_conformance_kit_test.cpp)

# One line per shipped plant (the name given to gainsched_add_plugin). A plant that needs its
# own SETTINGS or OPTIONS gets a call of its own.
gainsched_add_plant_conformance_test(shipped_plants_conformance PLUGIN
  cstr
  first_order
  cstr_seborg
  four_tank
  multistage_extraction
  van_de_vusse
)
