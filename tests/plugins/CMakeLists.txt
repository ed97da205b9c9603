# The controller plugins of plugins/, one folder each; cirl_mlp/ holds the tests that run cirl
# and mlp side by side (the two network policies of the paper: CIRL and pure RL).
add_subdirectory(pid)
add_subdirectory(gain_table)
add_subdirectory(cirl_mlp)
add_subdirectory(nmpc)
add_subdirectory(open_loop)
