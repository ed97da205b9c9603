# The controller and the shooting solver behind it (core/src/optimal_control, tested on its own
# with the optimal bound in tests/core/optimal_control), and its solve statistics in summaries.
gainsched_add_test(nmpc_test SOURCES nmpc_test.cpp)
gainsched_add_test(solve_statistics_test SOURCES solve_statistics_test.cpp)
gainsched_add_test(real_time_test SOURCES real_time_test.cpp)
gainsched_add_test(nmpc_constraints_test SOURCES nmpc_constraints_test.cpp)
# The model integrator chosen from the plant, and the steady-state target and terminal cost.
gainsched_add_test(model_choice_test SOURCES model_choice_test.cpp TEST_PLUGINS)
gainsched_add_test(phase_constraints_test SOURCES phase_constraints_test.cpp)
gainsched_add_test(real_time_constraints_test SOURCES real_time_constraints_test.cpp)
# Offset-free NMPC: the estimate of the ekf replaces the model's disturbance, parameter, bias.
gainsched_add_test(offset_free_test SOURCES offset_free_test.cpp)
gainsched_add_test(nmpc_nominal_model_test SOURCES nmpc_nominal_model_test.cpp)
