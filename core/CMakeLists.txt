# libgainsched: the SDK plugins build against (include/gainsched) and the engine behind the CLI.
configure_file(version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/gainsched/version.hpp" @ONLY)

# Presets are YAML documents compiled into the library, so an installed CLI needs no data files:
# src/experiment/presets.cpp includes the generated table.
set(GAINSCHED_PRESETS paper)
set(preset_table "${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_presets.inc")
set(preset_inputs "")
foreach(preset IN LISTS GAINSCHED_PRESETS)
  list(APPEND preset_inputs "${CMAKE_CURRENT_SOURCE_DIR}/presets/${preset}.yaml")
endforeach()
add_custom_command(OUTPUT "${preset_table}"
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${preset_table} "-DPRESETS=${preset_inputs}"
          -P "${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake"
  DEPENDS ${preset_inputs} "${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake"
  COMMENT "Embedding experiment presets")

# One list per room of src/ (docs/architecture.md). The SDK's types first: plugins build on them.
set(gainsched_sdk_sources
  src/sdk/constraint.cpp src/sdk/error.cpp src/sdk/random.cpp src/sdk/plant.cpp src/sdk/plant_variable_names.cpp
  src/sdk/plant_derivatives.cpp src/sdk/own_solver_plant.cpp src/sdk/controller.cpp
  src/sdk/optimizer.cpp src/sdk/estimator.cpp)
set(gainsched_io_sources
  src/io/csv.cpp src/io/regular_file.cpp src/io/atomic_file.cpp src/io/output_path.cpp
  src/io/crash_report.cpp src/io/temporary_folders.cpp)
set(gainsched_policy_sources
  src/policy/activation.cpp src/policy/network.cpp src/policy/network_gain_policy.cpp
  src/policy/observation_features.cpp src/policy/pid_law.cpp src/policy/pid_settings.cpp)
set(gainsched_loop_sources
  src/loop/history.cpp src/loop/schedule.cpp src/loop/scenario.cpp src/loop/closed_loop.cpp
  src/loop/episode_stepper.cpp src/loop/rollouts.cpp src/loop/trajectory.cpp
  src/loop/controller_statistics.cpp src/loop/constraints.cpp src/loop/sensors.cpp
  src/loop/sensor_model.cpp src/loop/estimation_errors.cpp
  src/loop/parameter_sampling.cpp)
set(gainsched_experiment_sources
  src/experiment/config.cpp src/experiment/identifier.cpp src/experiment/experiment.cpp
  src/experiment/plant_section.cpp src/experiment/loop_section.cpp src/experiment/loop_cost.cpp
  src/experiment/loop_noise.cpp src/experiment/loop_initial_inputs.cpp
  src/experiment/loop_setpoint_lag.cpp src/experiment/loop_input_delay.cpp
  src/experiment/loop_measurements.cpp
  src/experiment/loop_constraints.cpp
  src/experiment/scenario_section.cpp src/experiment/scenario_parameters.cpp
  src/experiment/controller_section.cpp src/experiment/controller_estimator.cpp
  src/experiment/presets.cpp "${preset_table}")
set(gainsched_plugin_sources
  src/plugin/plugin_loader.cpp src/plugin/elf_check.cpp src/plugin/plugin_probe.cpp)
set(gainsched_integrator_sources
  src/integrators/integrator.cpp src/integrators/sundials_glue.cpp
  src/integrators/sundials_integrator.cpp src/integrators/cvode_integrator.cpp
  src/integrators/arkode_integrator.cpp src/integrators/dopri5_integrator.cpp
  src/integrators/integrator_choice.cpp)
set(gainsched_distributed_sources
  src/distributed/distributed.cpp
  $<IF:$<BOOL:${GAINSCHED_MPI}>,src/distributed/distributed_mpi.cpp,src/distributed/distributed_serial.cpp>)
set(gainsched_training_sources
  src/training/thread_pool.cpp src/training/fitness.cpp src/training/training_spec.cpp
  src/training/trainer.cpp src/training/checked_optimizer.cpp src/training/training_outcome.cpp
  src/training/constraint_penalty.cpp
  src/training/fingerprint.cpp src/training/behaviour_cloning.cpp)
set(gainsched_study_sources
  src/study/study_plan.cpp src/study/study_runner.cpp src/study/study_trainings.cpp
  src/study/policy_evaluation.cpp src/study/training_record.cpp src/study/policy_file.cpp
  src/study/study_report.cpp src/study/plots.cpp src/study/constraint_overlay.cpp
  src/study/robustness.cpp src/study/drawn_plant_bounds.cpp)
set(gainsched_analysis_sources
  src/analysis/metrics.cpp src/analysis/steady_state.cpp src/analysis/analysis_settings.cpp
  src/analysis/setpoint_reachability.cpp src/analysis/estimation_replay.cpp)
set(gainsched_design_sources
  src/design/operating_points.cpp src/design/local_model.cpp src/design/tuning_rules.cpp
  src/design/loop_margins.cpp src/design/linear_analysis.cpp
  src/design/gain_schedule_design.cpp src/design/design_report.cpp
  src/design/design_arguments.cpp src/design/operating_point_constraints.cpp)
set(gainsched_optimal_control_sources
  src/optimal_control/variational_system.cpp
  src/optimal_control/second_order_variational_system.cpp
  src/optimal_control/shooting_transcription.cpp
  src/optimal_control/ipopt_shooting_backend.cpp src/optimal_control/shooting_solver.cpp
  src/optimal_control/prescribed_inputs.cpp src/optimal_control/optimal_bound.cpp
  src/optimal_control/optimal_bound_report.cpp src/optimal_control/stagewise_qp.cpp
  src/optimal_control/real_time_iteration.cpp src/optimal_control/steady_state_target.cpp
  src/optimal_control/interval_sensitivities.cpp)

add_library(gainsched SHARED
  ${gainsched_sdk_sources} ${gainsched_io_sources} ${gainsched_policy_sources}
  ${gainsched_loop_sources} ${gainsched_experiment_sources} ${gainsched_plugin_sources}
  ${gainsched_integrator_sources} ${gainsched_distributed_sources} ${gainsched_training_sources}
  ${gainsched_study_sources} ${gainsched_analysis_sources} ${gainsched_design_sources}
  ${gainsched_optimal_control_sources})
add_library(gainsched::gainsched ALIAS gainsched)
# Ipopt (optimal control, src/optimal_control/) stays inside the library: no SDK header includes it.
# Only libipopt itself is linked, not the rest of pkg-config's list: Debian's sequential MUMPS
# (libdmumps_seq, libmumps_common_seq, which libipopt needs) defines stand-ins for MPI_Init,
# MPI_Comm_rank, MPI_Finalize and MPI_Wtime. Linked directly, they could come before Open MPI in
# the lookup order, and a distributed run would start with the stand-in MPI_Init (seen: a rank
# crashing in distributed_test). One level further down, the real MPI is always found first.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED ipopt)
find_library(GAINSCHED_IPOPT_LIBRARY ipopt HINTS ${IPOPT_LIBRARY_DIRS} REQUIRED)
target_link_libraries(gainsched PRIVATE ${GAINSCHED_IPOPT_LIBRARY})
# Only the file that talks to Ipopt sees its headers (as system headers: their warnings are not ours).
list(TRANSFORM IPOPT_INCLUDE_DIRS PREPEND "-isystem" OUTPUT_VARIABLE ipopt_includes)
set_source_files_properties(src/optimal_control/ipopt_shooting_backend.cpp PROPERTIES
  COMPILE_OPTIONS "${ipopt_includes};${IPOPT_CFLAGS_OTHER}")
target_include_directories(gainsched PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(gainsched PRIVATE src "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_compile_features(gainsched PUBLIC cxx_std_20)
target_link_libraries(gainsched
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE gainsched::warnings yaml-cpp fmt::fmt Boost::filesystem ${CMAKE_DL_LIBS} Threads::Threads
          SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
target_compile_definitions(gainsched PRIVATE
  GAINSCHED_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/gainsched/plugins"
  GAINSCHED_PLUGIN_SUBDIR="gainsched/plugins")
# MPI stays inside the library (src/distributed/distributed_mpi.cpp): the SDK headers and the
# plugins never see it, and a build without it needs no MPI at all.
if(GAINSCHED_MPI)
  # The C API from C++ (the project enables no C), without the removed MPI C++ bindings.
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI 3.0 REQUIRED COMPONENTS CXX)
  target_link_libraries(gainsched PRIVATE MPI::MPI_CXX)
endif()
# The engine's internals (gs::detail, declared in src/'s own headers) are not exported: only the
# SDK and the engine API (include/gainsched/) are the library's interface.
set(engine_symbols "${CMAKE_CURRENT_SOURCE_DIR}/exported_symbols.map")
target_link_options(gainsched PRIVATE "LINKER:--version-script=${engine_symbols}")
set_property(TARGET gainsched APPEND PROPERTY LINK_DEPENDS "${engine_symbols}")
set_target_properties(gainsched PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME gainsched)

add_subdirectory(cli)
