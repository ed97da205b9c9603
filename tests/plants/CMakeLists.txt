# The plant plugins of plants/, one folder each: physics tests that load the plugin from the
# build tree (plant_test_support.hpp in tests/support), then every shipped plant through the
# conformance kit (core/include/gainsched/testing/plant_conformance.hpp).
add_subdirectory(cstr)
add_subdirectory(first_order)
add_subdirectory(cstr_seborg)
add_subdirectory(four_tank)
add_subdirectory(multistage_extraction)
add_subdirectory(van_de_vusse)
add_subdirectory(fmu)

# examples/custom_plant is not built in this tree; tests/install runs the installed kit over it,
# built against an installed gainsched.
include(GainschedConformance)

# One line per shipped plant (the name given to gainsched_add_plugin). A plant that needs its
# own SETTINGS or OPTIONS gets a call of its own (plants/fmu has one).
gainsched_add_plant_conformance_test(shipped_plants_conformance PLUGIN
  cstr
  first_order
  cstr_seborg
  four_tank
  multistage_extraction
  van_de_vusse
)
