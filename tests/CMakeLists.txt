find_package(Catch2 2 REQUIRED)
include(Catch)

file(GLOB SPHLAB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(sphlab_tests test_main.cpp ${SPHLAB_TEST_SOURCES})
target_link_libraries(sphlab_tests PRIVATE sphlab_core Catch2::Catch2 Eigen3::Eigen)
target_compile_definitions(sphlab_tests PRIVATE
  SPHLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPHLAB_BINARY="$<TARGET_FILE:sphlab>")
add_dependencies(sphlab_tests sphlab)
# One thread per test: ctest runs tests side by side (-j), and oversubscribed OpenMP spins.
# --warn NoTests: a test whose name ctest cannot pass back to Catch (a ';' splits it) fails
# instead of passing with no test run.
# Under the sanitizers (SPHLAB_SANITIZE), the tests tagged [long] are left out: physics
# regressions over 0.35-1 s of simulated time, 8-10x slower there, whose models shorter tests
# run under the sanitizers too (dynamic_particles, modified_dynamic, boundary, pair_terms,
# shipped_scenes_regression); the main suite runs them all.
set(SPHLAB_TEST_FILTER "~[threads]~[mpi]")
if(SPHLAB_SANITIZE)
  string(APPEND SPHLAB_TEST_FILTER "~[long]")
endif()
catch_discover_tests(sphlab_tests TEST_SPEC "${SPHLAB_TEST_FILTER}" EXTRA_ARGS --warn NoTests PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# Tests tagged [threads] compare 1 and 2 threads: label "threads" (ctest -L threads), run alone
# with two threads so that races can show.
catch_discover_tests(sphlab_tests TEST_SPEC "[threads]" TEST_PREFIX "threads: " EXTRA_ARGS --warn NoTests
                     PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2" LABELS threads RUN_SERIAL TRUE)

# Tests tagged [mpi] run sphlab under mpirun (1-4 ranks, oversubscribed): label "mpi", one at a
# time, registered only when the build has MPI.
if(SPHLAB_MPI)
  catch_discover_tests(sphlab_tests TEST_SPEC "[mpi]" EXTRA_ARGS --warn NoTests PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1" LABELS mpi RUN_SERIAL TRUE)
endif()

# Out-of-tree plugin: install, build examples/external_plugin against it, load and run it.
add_test(NAME external_plugin_library_builds_loads_and_acts
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/external_plugin_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(external_plugin_library_builds_loads_and_acts PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 300)

# Every script answers --help (exit 0, a usage line) without running anything.
add_test(NAME every_script_answers_help COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts_help_test.sh ${PROJECT_SOURCE_DIR})
