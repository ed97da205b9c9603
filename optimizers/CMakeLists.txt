add_subdirectory(random_search)
add_subdirectory(pso)
add_subdirectory(de)
add_subdirectory(pagmo)
