# cases/: the Case struct, the strict TOML loader, and the case library (*.toml).
granval_module(NAME granval_cases DIR . LIBS tomlplusplus::tomlplusplus TEST_LIBS fmt::fmt)
include(${CMAKE_CURRENT_SOURCE_DIR}/tests.cmake)
