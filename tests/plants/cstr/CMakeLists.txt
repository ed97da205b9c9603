gainsched_add_test(cstr_plant_test SOURCES cstr_plant_test.cpp)
# The CSTR test loads the plugin from the build tree, so it has to be built first.
if(TARGET gainsched_plant_cstr)
  add_dependencies(cstr_plant_test gainsched_plant_cstr)
endif()
