# The `fmu` plant plugin (FMI 2.0 Model Exchange, docs/fmu.md) and the FMUs shipped with it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(pugixml REQUIRED)

gainsched_add_plugin(fmu KIND plant SOURCES
  fmu_plant.cpp
  fmu_instance.cpp
  co_simulation_integrator.cpp
  fmu_binary.cpp
  model_description.cpp
  unpacked_fmu.cpp)
target_link_libraries(${GAINSCHED_LAST_PLUGIN_TARGET} PRIVATE fmt::fmt pugixml::pugixml
                      PkgConfig::LIBZIP)

# Shipped FMUs live in <libdir>/gainsched/fmus, beside the plugin folder: the plugin finds a bare
# `fmu: cstr.fmu` there (examples/fmu_plant).
include(GainschedFmu)
set(GAINSCHED_FMU_BUILD_DIR "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/gainsched/fmus"
    CACHE INTERNAL "Where the build tree's shipped FMUs are")
gainsched_add_fmu(cstr
  MODEL_DESCRIPTION "${PROJECT_SOURCE_DIR}/examples/fmu_plant/cstr/modelDescription.xml"
  SOURCES "${PROJECT_SOURCE_DIR}/examples/fmu_plant/cstr/cstr.c"
  OUTPUT_DIRECTORY "${GAINSCHED_FMU_BUILD_DIR}")
install(FILES "${GAINSCHED_FMU_BUILD_DIR}/cstr.fmu"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/gainsched/fmus")
