cmake_minimum_required(VERSION 3.25)
project(sphlab VERSION 0.2.0 LANGUAGES CXX)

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

include(GNUInstallDirs)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenMP REQUIRED)
# Fixed-size vectors and small matrices: pair terms' accumulation, per-particle vector and
# matrix fields, per-particle solves (mDBC's extrapolation, kernel gradient correction).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Command-line parsing of sphlab and sphlab-bench (Debian libcli11-dev, header only).
find_package(CLI11 CONFIG REQUIRED)

add_compile_options(-Wall -Wextra)
# sqrt without errno, and comparisons that may be if-converted (no code reads errno or the
# floating-point exception flags), so that loops with sqrt, min/max and selects vectorise;
# neither flag changes a computed value. No contraction of a * b + c into one FMA: the
# compiler contracts a vectorised loop's body and its scalar remainder differently, so a
# pair's value would depend on its position in a block, and a block's bounds differ between
# rank counts (the MPI runs are bit-identical to one process).
add_compile_options(-fno-math-errno -fno-trapping-math -ffp-contract=off)
# The hot loops are written to vectorise; -march=native lets them use this CPU's widest SIMD
# (docs/benchmarks.md). Turn off for binaries that must run on other CPUs.
option(SPHLAB_NATIVE "Compile for the building machine's CPU (-march=native)" ON)
if(SPHLAB_NATIVE)
  add_compile_options(-march=native)
endif()
# Sanitizers for the whole build: cmake -DSPHLAB_SANITIZE=ON (AddressSanitizer + UBSan).
option(SPHLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SPHLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The fuzzer's coverage feedback comes from the code that reads and checks a scene; the solver's
# hot loops stay without it (coverage of every comparison there slowed the sanitized suite,
# which shares this build, about 10x).
if(SPHLAB_FUZZ)
  add_compile_options(-fsanitize=address,undefined)
  set(SPHLAB_FUZZED_SOURCES framework/src/scene.cpp framework/src/scene_checks.cpp framework/src/scene_text.cpp
                            framework/src/params.cpp framework/src/registry.cpp framework/src/diagnostics.cpp)
endif()
# GCC 12 reports false -Wrestrict positives inside std::string (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()

# The engine and the built-in models, as one shared library: libsphlab_core.so. Models
# register themselves with static objects; every object file of a shared library is kept, so
# none is dropped (a static archive would let the linker drop them), and plugin libraries
# loaded at run time register into the same registry.
file(GLOB SPHLAB_FRAMEWORK_SOURCES CONFIGURE_DEPENDS framework/src/*.cpp)
file(GLOB SPHLAB_PLUGIN_SOURCES CONFIGURE_DEPENDS plugins/*/*.cpp)
add_library(sphlab_core SHARED ${SPHLAB_FRAMEWORK_SOURCES} ${SPHLAB_PLUGIN_SOURCES})
add_library(sphlab::core ALIAS sphlab_core)
# The version's one source is project() above; plugins see it as sphlab/version.hpp.
configure_file(framework/include/sphlab/version.hpp.in ${PROJECT_BINARY_DIR}/include/sphlab/version.hpp @ONLY)
target_include_directories(sphlab_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>
         $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE plugins)
target_link_libraries(sphlab_core PUBLIC nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog OpenMP::OpenMP_CXX
                                         Eigen3::Eigen
                                  PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(sphlab_core PROPERTIES VERSION ${PROJECT_VERSION} EXPORT_NAME core)
if(SPHLAB_FUZZ)
  set_source_files_properties(${SPHLAB_FUZZED_SOURCES} PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()
# One run over several processes (mpirun -np N sphlab run, docs/distributed.md): on when MPI is
# found (Debian libopenmpi-dev). Only framework/src/communicator.cpp sees MPI.
find_package(MPI COMPONENTS CXX QUIET)
option(SPHLAB_MPI "Build with MPI: sphlab run under mpirun runs one simulation over the ranks" ${MPI_CXX_FOUND})
if(SPHLAB_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(sphlab_core PRIVATE MPI::MPI_CXX)
  target_compile_definitions(sphlab_core PRIVATE SPHLAB_MPI)
endif()

add_executable(sphlab apps/sphlab.cpp)
target_link_libraries(sphlab PRIVATE sphlab_core CLI11::CLI11)
# Benchmarks of the paper's scheme (docs/benchmarks.md); holds the hand-fused reference loop.
add_executable(sphlab-bench apps/sphlab_bench.cpp apps/bench_machine.cpp)
target_link_libraries(sphlab-bench PRIVATE sphlab_core CLI11::CLI11)
set_target_properties(sphlab PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# cmake --install: headers, library, command and a CMake package (find_package(sphlab)).
include(CMakePackageConfigHelpers)
install(TARGETS sphlab_core sphlab EXPORT sphlabTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY framework/include/sphlab DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "*.in" EXCLUDE)
install(FILES ${PROJECT_BINARY_DIR}/include/sphlab/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sphlab)
# What the command finds relative to itself (bin/../share/sphlab): plot scripts, scenes,
# studies, reference data, docs, licence.
install(DIRECTORY scripts scenes studies data docs DESTINATION ${CMAKE_INSTALL_DATADIR}/sphlab)
install(FILES LICENSE CITATION.cff README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/sphlab)
install(EXPORT sphlabTargets NAMESPACE sphlab:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphlab)
configure_package_config_file(cmake/sphlabConfig.cmake.in ${PROJECT_BINARY_DIR}/sphlabConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphlab)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sphlabConfigVersion.cmake COMPATIBILITY ExactVersion)
install(FILES ${PROJECT_BINARY_DIR}/sphlabConfig.cmake ${PROJECT_BINARY_DIR}/sphlabConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphlab)

if(SPHLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SPHLAB_FUZZ)
  add_executable(scene_fuzzer tests/fuzz/scene_fuzzer.cpp)
  target_compile_options(scene_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(scene_fuzzer PRIVATE sphlab_core)
endif()

