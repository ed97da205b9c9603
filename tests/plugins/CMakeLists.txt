# Plugins that misbehave on purpose. They are built into a folder of their own, never into the
# build tree's plugin folder, and are not installed.
set(GAINSCHED_TEST_PLUGIN_DIR "${CMAKE_CURRENT_BINARY_DIR}/test_plugins")
# tests/distributed runs them too.
set(GAINSCHED_TEST_PLUGIN_DIR "${GAINSCHED_TEST_PLUGIN_DIR}" PARENT_SCOPE)
set(test_plugins "")
foreach(plugin bad_abi:plant-bad_abi throwing_plant:plant-throwing
               throwing_controller:controller-throwing_controller not_a_plugin:not_a_plugin
               fragile_plant:plant-fragile forgetful_optimizer:optimizer-forgetful
               faulty_node_plant:plant-faulty_node previous_abi:plant-previous_abi
               timeless_plant:plant-timeless
               misbehaving_optimizer:optimizer-misbehaving
               misbehaving_controller:controller-misbehaving_controller
               misbehaving_plant:plant-misbehaving)
  string(REPLACE ":" ";" parts "${plugin}")
  list(GET parts 0 source)
  list(GET parts 1 file)
  add_library(test_plugin_${source} MODULE test_plugins/${source}.cpp)
  target_link_libraries(test_plugin_${source} PRIVATE gainsched::gainsched)
  set_target_properties(test_plugin_${source} PROPERTIES
    PREFIX "" OUTPUT_NAME "gainsched-${file}"
    LIBRARY_OUTPUT_DIRECTORY "${GAINSCHED_TEST_PLUGIN_DIR}"
    CXX_VISIBILITY_PRESET hidden)
  list(APPEND test_plugins test_plugin_${source})
endforeach()
# In a folder of its own: every scan of the main test folder would list it as unusable.
set(GAINSCHED_STATIC_THROW_PLUGIN_DIR "${GAINSCHED_TEST_PLUGIN_DIR}/static_init")
add_library(test_plugin_static_throw_plant MODULE test_plugins/static_throw_plant.cpp)
target_link_libraries(test_plugin_static_throw_plant PRIVATE gainsched::gainsched)
set_target_properties(test_plugin_static_throw_plant PROPERTIES
  PREFIX "" OUTPUT_NAME "gainsched-plant-static_throw"
  LIBRARY_OUTPUT_DIRECTORY "${GAINSCHED_STATIC_THROW_PLUGIN_DIR}"
  CXX_VISIBILITY_PRESET hidden)
list(APPEND test_plugins test_plugin_static_throw_plant)

gainsched_add_test(plugin_loader_test SOURCES plugin_loader_test.cpp)
add_dependencies(plugin_loader_test ${test_plugins})
target_compile_definitions(plugin_loader_test PRIVATE
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}")

gainsched_add_test(pid_controller_test SOURCES pid_controller_test.cpp)
gainsched_add_test(plugin_fault_test SOURCES plugin_fault_test.cpp)
add_dependencies(plugin_fault_test ${test_plugins})
target_compile_definitions(plugin_fault_test PRIVATE
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}")

gainsched_add_test(policy_evaluation_test SOURCES policy_evaluation_test.cpp)

gainsched_add_test(training_test SOURCES training_test.cpp)
add_dependencies(training_test ${test_plugins})
target_compile_definitions(training_test PRIVATE
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}")

gainsched_add_test(checkpoint_test SOURCES checkpoint_test.cpp)
add_dependencies(checkpoint_test ${test_plugins})
target_compile_definitions(checkpoint_test PRIVATE
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}")

# The checks on what plugins hand the engine, bad plugin files, and the crash report.
gainsched_add_test(plugin_contract_test SOURCES plugin_contract_test.cpp)
add_dependencies(plugin_contract_test ${test_plugins})
target_compile_definitions(plugin_contract_test PRIVATE
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}")
gainsched_add_test(plugin_file_test SOURCES plugin_file_test.cpp)
add_dependencies(plugin_file_test ${test_plugins})
target_compile_definitions(plugin_file_test PRIVATE
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}"
  GAINSCHED_STATIC_THROW_PLUGIN_DIR="${GAINSCHED_STATIC_THROW_PLUGIN_DIR}")
