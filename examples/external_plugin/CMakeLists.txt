# An out-of-tree sphlab plugin library: two models, built against an installed sphlab.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/sphlab/prefix && cmake --build build
#   sphlab run scene.json --plugin build/libsphlab_example_models.so   (or the scene's "plugins")
cmake_minimum_required(VERSION 3.25)
project(sphlab_example_models LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(sphlab 0.2.0 EXACT REQUIRED)

add_library(sphlab_example_models MODULE morris_laminar_viscosity.cpp max_speed_observer.cpp)
target_compile_options(sphlab_example_models PRIVATE -Wall -Wextra)
target_link_libraries(sphlab_example_models PRIVATE sphlab::core)
