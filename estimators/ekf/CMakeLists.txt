gainsched_add_plugin(ekf KIND estimator SOURCES ekf_estimator.cpp augmented_model.cpp ekf_setup.cpp)
