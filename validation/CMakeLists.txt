# validation/: from profiles to verdicts (measure, classify, judge, report) and the granval CLI.
granval_module(NAME granval_validation DIR . LIBS granval_theory granval_sim granval_cases
               Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus)
file(GLOB cli_srcs CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(granval ${cli_srcs})
target_link_libraries(granval PRIVATE granval_validation CLI11::CLI11 nlohmann_json::nlohmann_json
                      fmt::fmt granval_options)
# validate --mpi (src/cli/mpi_sweep.cpp): optional; without MPI the flag is an error (exit 2).
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  target_link_libraries(granval PRIVATE MPI::MPI_C)
  target_compile_definitions(granval PRIVATE GRANVAL_HAVE_MPI=1 OMPI_SKIP_MPICXX=1)
  message(STATUS "granval: validate --mpi with MPI ${MPI_C_VERSION} (${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "granval: MPI not found: validate --mpi is not available")
endif()

# The README's example commands (validation/tests/readme): label validation; the validate
# example judges the stored runs of the ci fixtures it needs.
add_executable(granval_readme_examples_test tests/readme/readme_examples_test.cpp)
target_link_libraries(granval_readme_examples_test PRIVATE GTest::gtest_main granval_options)
target_compile_definitions(granval_readme_examples_test PRIVATE
                           GRANVAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           GRANVAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(granval_readme_examples_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_BINARY_DIR}/tests)
add_test(NAME readme.examples COMMAND granval_readme_examples_test)
set_tests_properties(readme.examples PROPERTIES LABELS validation TIMEOUT 600 FIXTURES_REQUIRED
                     "ci.system_A.dsmc;ci.system_E.dsmc;ci.system_E.edmd")

# validate --mpi on 2 ranks (tests/mpi/): only where MPI and its mpiexec are found.
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(granval_validation_mpi_tests tests/mpi/cli_mpi_test.cpp)
  target_link_libraries(granval_validation_mpi_tests PRIVATE granval_validation GTest::gtest_main
                        granval_options)
  target_include_directories(granval_validation_mpi_tests PRIVATE tests)
  target_compile_definitions(granval_validation_mpi_tests PRIVATE
                             GRANVAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             GRANVAL_BINARY_DIR="${PROJECT_BINARY_DIR}"
                             GRANVAL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  set_target_properties(granval_validation_mpi_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(granval_validation_mpi_tests PROPERTIES LABELS validation TIMEOUT 600
                       DISCOVERY_TIMEOUT 60)
endif()
