# The estimator plugins, one folder each (docs/plugins.md#estimators).
add_subdirectory(ekf)
