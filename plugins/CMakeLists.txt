add_subdirectory(pid)
