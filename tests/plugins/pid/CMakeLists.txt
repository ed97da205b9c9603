gainsched_add_test(pid_controller_test SOURCES pid_controller_test.cpp)
# The paper's static PID against the reference implementation's rollouts (tests/reference).
gainsched_add_test(golden_static_pid_test SOURCES golden_static_pid_test.cpp)
