# A project outside the gainsched tree that runs the installed plant conformance kit over a plant
# plugin it did not build: what tests/install/install_and_build_custom_plant.sh configures, with
#   -DCMAKE_PREFIX_PATH=<gainsched prefix> -DPLANT_PLUGIN=<path to gainsched-plant-<name>.so>
cmake_minimum_required(VERSION 3.25)
project(conformance_consumer CXX)
enable_testing()

# COMPONENTS conformance: fail here, not at the first kit call, when GoogleTest is missing.
find_package(gainsched REQUIRED COMPONENTS conformance)
if(NOT PLANT_PLUGIN)
  message(FATAL_ERROR "set PLANT_PLUGIN to the plugin's .so")
endif()

gainsched_add_plant_conformance_test(plant_conformance PLUGIN "${PLANT_PLUGIN}")
