# Plugins that misbehave on purpose. They are built into a folder of their own, never into the
# build tree's plugin folder, and are not installed. gainsched_add_test(... TEST_PLUGINS) builds
# them all before its test; tests/core/distributed and experiment_limits_test name the one they run.
set(GAINSCHED_TEST_PLUGIN_DIR "${CMAKE_CURRENT_BINARY_DIR}/test_plugins")
set(test_plugins "")
foreach(plugin bad_abi:plant-bad_abi throwing_plant:plant-throwing
               throwing_controller:controller-throwing_controller not_a_plugin:not_a_plugin
               fragile_plant:plant-fragile forgetful_optimizer:optimizer-forgetful
               faulty_node_plant:plant-faulty_node previous_abi:plant-previous_abi
               timeless_plant:plant-timeless named_by_settings_plant:plant-named_by_settings
               misbehaving_optimizer:optimizer-misbehaving
               misbehaving_controller:controller-misbehaving_controller
               misbehaving_plant:plant-misbehaving input_free_plant:plant-input_free
               stiff_plant:plant-stiff)
  string(REPLACE ":" ";" parts "${plugin}")
  list(GET parts 0 source)
  list(GET parts 1 file)
  add_library(test_plugin_${source} MODULE ${source}.cpp)
  target_link_libraries(test_plugin_${source} PRIVATE gainsched::gainsched)
  set_target_properties(test_plugin_${source} PROPERTIES
    PREFIX "" OUTPUT_NAME "gainsched-${file}"
    LIBRARY_OUTPUT_DIRECTORY "${GAINSCHED_TEST_PLUGIN_DIR}"
    CXX_VISIBILITY_PRESET hidden)
  list(APPEND test_plugins test_plugin_${source})
endforeach()
# In a folder of its own: every scan of the main test folder would list it as unusable.
set(GAINSCHED_STATIC_THROW_PLUGIN_DIR "${GAINSCHED_TEST_PLUGIN_DIR}/static_init")
add_library(test_plugin_static_throw_plant MODULE static_throw_plant.cpp)
target_link_libraries(test_plugin_static_throw_plant PRIVATE gainsched::gainsched)
set_target_properties(test_plugin_static_throw_plant PROPERTIES
  PREFIX "" OUTPUT_NAME "gainsched-plant-static_throw"
  LIBRARY_OUTPUT_DIRECTORY "${GAINSCHED_STATIC_THROW_PLUGIN_DIR}"
  CXX_VISIBILITY_PRESET hidden)
list(APPEND test_plugins test_plugin_static_throw_plant)

# For the folders added after this one.
set(GAINSCHED_TEST_PLUGIN_DIR "${GAINSCHED_TEST_PLUGIN_DIR}" PARENT_SCOPE)
set(GAINSCHED_STATIC_THROW_PLUGIN_DIR "${GAINSCHED_STATIC_THROW_PLUGIN_DIR}" PARENT_SCOPE)
set(GAINSCHED_TEST_PLUGINS "${test_plugins}" PARENT_SCOPE)
