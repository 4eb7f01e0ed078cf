# validation/: from profiles to verdicts (measure, classify, judge, report) and the granval CLI.
granval_module(NAME granval_validation DIR . LIBS granval_theory granval_sim granval_cases
               Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt)
file(GLOB cli_srcs CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(granval ${cli_srcs})
target_link_libraries(granval PRIVATE granval_validation CLI11::CLI11 nlohmann_json::nlohmann_json
                      fmt::fmt granval_options)
