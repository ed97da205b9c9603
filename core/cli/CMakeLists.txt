add_executable(gainsched_cli main.cpp command_registry.cpp command_options.cpp output.cpp
                             simulate_command.cpp train_command.cpp evaluate_command.cpp
                             run_command.cpp analyze_command.cpp design_command.cpp
                             optimal_command.cpp stop_notice.cpp rollout_plots.cpp
                             setpoint_check.cpp analyze_linear.cpp estimate_command.cpp)
add_executable(gainsched::cli ALIAS gainsched_cli)
target_link_libraries(gainsched_cli PRIVATE gainsched::gainsched gainsched::warnings CLI11::CLI11
                                            fmt::fmt)
set_target_properties(gainsched_cli PROPERTIES
  OUTPUT_NAME gainsched
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS gainsched_cli RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
