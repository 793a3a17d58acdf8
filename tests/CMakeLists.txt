find_package(GTest REQUIRED)
find_package(PNG REQUIRED)  # report_test reads the plots and Chromium's screenshot
file(GLOB OOPS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(oops_tests ${OOPS_TEST_SOURCES})
target_link_libraries(oops_tests PRIVATE oops_run GTest::gtest_main PNG::PNG)
target_compile_definitions(oops_tests PRIVATE OOPS_BINARY="$<TARGET_FILE:oops>")
add_dependencies(oops_tests oops)  # cli_test runs the binary
include(GoogleTest)
gtest_discover_tests(oops_tests DISCOVERY_TIMEOUT 60)

if(OOPS_FUZZ)
  add_subdirectory(fuzz)
endif()

# the behaviour signatures of `oops bench` (bench/signatures.json): a change that is meant to make
# oops only faster must keep every one
add_test(NAME bench_signatures COMMAND oops bench --check)
set_tests_properties(bench_signatures PROPERTIES TIMEOUT 600)

# the MPI backend under mpirun (docs/cluster.md), only where CMake found MPI and its launcher
if(OOPS_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  add_executable(oops_mpi_tests mpi/cluster_test.cpp)
  target_link_libraries(oops_mpi_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(oops_mpi_tests PRIVATE OOPS_BINARY="$<TARGET_FILE:oops>"
                             OOPS_MPIEXEC="${MPIEXEC_EXECUTABLE}"
                             OOPS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(oops_mpi_tests oops)
  # one launch at a time: each starts several ranks on the 2 cores, and OpenMPI's session folders
  # of launches at once have collided
  gtest_discover_tests(oops_mpi_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 RESOURCE_LOCK mpi)
endif()
