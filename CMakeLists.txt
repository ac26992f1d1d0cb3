cmake_minimum_required(VERSION 3.25)
project(sphlab VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SPHLAB_BUILD_TESTS "Build the Catch2 test suite" ON)
# libFuzzer target for the scene loader (clang only): cmake -DSPHLAB_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
option(SPHLAB_FUZZ "Build the scene-loader fuzzer" OFF)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenMP REQUIRED)

add_compile_options(-Wall -Wextra)
# Sanitizers for the whole build: cmake -DSPHLAB_SANITIZE=ON (AddressSanitizer + UBSan).
option(SPHLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SPHLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The fuzzer instruments the libraries too.
if(SPHLAB_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
endif()
# GCC 12 reports false -Wrestrict positives inside std::string (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()

# The engine.
add_library(sphlab_framework STATIC
  framework/src/diagnostics.cpp
  framework/src/params.cpp
  framework/src/registry.cpp
  framework/src/particles.cpp
  framework/src/neighbours.cpp
  framework/src/scene.cpp
  framework/src/simulation.cpp
  framework/src/output.cpp
  framework/src/plugin_docs.cpp)
target_include_directories(sphlab_framework PUBLIC framework/include)
target_link_libraries(sphlab_framework PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog
                                              OpenMP::OpenMP_CXX)

# Models: one file each, registered by static objects. An OBJECT library keeps every object
# file in every program that links it (a static archive would let the linker drop them).
file(GLOB SPHLAB_PLUGIN_SOURCES CONFIGURE_DEPENDS plugins/*/*.cpp)
add_library(sphlab_plugins OBJECT ${SPHLAB_PLUGIN_SOURCES})
target_include_directories(sphlab_plugins PUBLIC plugins)
target_link_libraries(sphlab_plugins PUBLIC sphlab_framework)

add_executable(sphlab apps/sphlab.cpp)
target_link_libraries(sphlab PRIVATE sphlab_plugins sphlab_framework)

if(SPHLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SPHLAB_FUZZ)
  add_executable(scene_fuzzer tests/fuzz/scene_fuzzer.cpp)
  target_compile_options(scene_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(scene_fuzzer PRIVATE sphlab_plugins sphlab_framework)
endif()

