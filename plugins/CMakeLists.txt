add_subdirectory(pid)
add_subdirectory(cirl)
add_subdirectory(mlp)
add_subdirectory(gain_table)
