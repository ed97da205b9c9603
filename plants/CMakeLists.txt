add_subdirectory(cstr)
