# cases/: the Case struct, the strict TOML loader, and the case library (*.toml).
granval_module(NAME granval_cases DIR . LIBS tomlplusplus::tomlplusplus TEST_LIBS fmt::fmt)
# cases/tests.cmake (the validation ctest tests) is included by the root CMakeLists.txt after
# sim/, because it registers only the methods built.
