gainsched_add_test(atomic_file_test SOURCES atomic_file_test.cpp)
gainsched_add_test(write_target_test SOURCES write_target_test.cpp)
gainsched_add_test(csv_test SOURCES csv_test.cpp)
gainsched_add_test(output_integrity_test SOURCES output_integrity_test.cpp)
# The signal-safe registry of temporary folders (the FMU plant's unpack folders are in it).
gainsched_add_test(temporary_folders_test SOURCES temporary_folders_test.cpp)
