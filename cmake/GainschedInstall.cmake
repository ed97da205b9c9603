include(CMakePackageConfigHelpers)

install(TARGETS gainsched gainsched_warnings EXPORT gainschedTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(DIRECTORY core/include/gainsched DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(FILES "${PROJECT_BINARY_DIR}/core/include/gainsched/version.hpp"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/gainsched")
install(EXPORT gainschedTargets NAMESPACE gainsched::
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/gainsched")

configure_package_config_file(cmake/gainschedConfig.cmake.in
  "${PROJECT_BINARY_DIR}/gainschedConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/gainsched"
  PATH_VARS GAINSCHED_PLUGIN_SUBDIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/gainschedConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/gainschedConfig.cmake"
              "${PROJECT_BINARY_DIR}/gainschedConfigVersion.cmake"
              cmake/GainschedPlugin.cmake
              cmake/GainschedConformance.cmake
              cmake/GainschedFmu.cmake  # include("${gainsched_DIR}/GainschedFmu.cmake"): C sources into an FMU
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/gainsched")
