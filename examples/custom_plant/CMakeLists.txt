# A gainsched plant plugin built outside the gainsched tree, against an installed gainsched:
#   cmake -S . -B build -G Ninja -DCMAKE_PREFIX_PATH=<gainsched prefix>
#   cmake --build build
cmake_minimum_required(VERSION 3.25)
project(custom_plant CXX)

find_package(gainsched REQUIRED)

# Produces build/gainsched-plant-heated_tank.so, the file the loader looks for when an experiment
# asks for `plugin: heated_tank`.
gainsched_add_plugin(heated_tank KIND plant SOURCES heated_tank.cpp)
