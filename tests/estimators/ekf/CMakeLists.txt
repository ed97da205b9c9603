# The EKF against the discrete Kalman filter (DARE), on a disturbance step, its observability
# check and settings, and the estimator conformance checks.
gainsched_add_test(ekf_test SOURCES ekf_test.cpp)
# ekf's model: the nominal one (plant.parameters) unless its `parameters:` say otherwise.
gainsched_add_test(ekf_nominal_model_test SOURCES ekf_nominal_model_test.cpp)
