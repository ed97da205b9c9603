# The fmu plant (plants/fmu, docs/fmu.md): the shipped CSTR FMU against the native cstr plant,
# the refusals, thread independence, and the conformance kit over the FMU plant.
add_subdirectory(models)

gainsched_add_test(fmu_plant_test SOURCES fmu_plant_test.cpp)
target_compile_definitions(fmu_plant_test PRIVATE
  GAINSCHED_TEST_FMU_DIR="${GAINSCHED_TEST_FMU_DIR}"
  GAINSCHED_FMU_BUILD_DIR="${GAINSCHED_FMU_BUILD_DIR}"
  GAINSCHED_TEST_FMU_MODELS_DIR="${CMAKE_CURRENT_BINARY_DIR}/models"
  GAINSCHED_CSTR_FMU_CONTENTS="${PROJECT_BINARY_DIR}/plants/fmu/cstr_fmu_contents")
target_link_libraries(fmu_plant_test PRIVATE ${CMAKE_DL_LIBS})

get_property(test_fmus DIRECTORY models PROPERTY BUILDSYSTEM_TARGETS)
add_dependencies(fmu_plant_test cstr_fmu ${test_fmus})

include(GainschedConformance)
gainsched_add_plant_conformance_test(fmu_plant_conformance PLUGIN fmu
  SETTINGS "{fmu: ${GAINSCHED_FMU_BUILD_DIR}/cstr.fmu, disturbances: [Caf]}")
add_dependencies(fmu_plant_conformance cstr_fmu)

# gainsched_add_fmu() without a build type compiles the model optimised (configures only).
add_test(NAME fmu.add_fmu_optimised_without_build_type
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/add_fmu_build_type
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/add_fmu_build_type.cmake)
