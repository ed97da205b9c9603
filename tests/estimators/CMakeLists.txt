# The estimator plugins of estimators/, one folder each.
add_subdirectory(ekf)
