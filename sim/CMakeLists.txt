# sim/: simulators. core/ is shared by all (units, RNG, thermal wall, sampler, HDF5, progress);
# each method is its own library; granval_sim is the name → factory table over all of them.
add_library(granval_sim_core STATIC)
file(GLOB core_srcs CONFIGURE_DEPENDS core/*.cpp)
target_sources(granval_sim_core PRIVATE ${core_srcs})
target_include_directories(granval_sim_core PUBLIC include ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(granval_sim_core PUBLIC granval_cases granval_theory ${HDF5_C_LIBRARIES}
                      PRIVATE granval_options)
target_compile_definitions(granval_sim_core PUBLIC ${HDF5_C_DEFINITIONS})

# Test support (sim/testing/): case builders and block statistics shared by the sim tests and
# bench/ programs; not part of the library.
add_library(granval_sim_testing INTERFACE)
target_include_directories(granval_sim_testing INTERFACE testing)
target_link_libraries(granval_sim_testing INTERFACE granval_sim_core)
target_compile_definitions(granval_sim_testing INTERFACE GRANVAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           GRANVAL_BINARY_DIR="${PROJECT_BINARY_DIR}")

set(GRANVAL_SIMULATORS "")
foreach(method dsmc edmd)
  file(GLOB msrcs CONFIGURE_DEPENDS ${method}/*.cpp)
  if(msrcs)
    add_library(granval_${method} STATIC ${msrcs})
    target_link_libraries(granval_${method} PUBLIC granval_sim_core PRIVATE granval_options)
    list(APPEND GRANVAL_SIMULATORS ${method})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lammps/CMakeLists.txt AND NOT GRANVAL_LAMMPS STREQUAL "OFF")
  add_subdirectory(lammps)  # defines granval_lammps when LAMMPS is found
  if(TARGET granval_lammps)
    list(APPEND GRANVAL_SIMULATORS lammps)
  endif()
endif()

add_library(granval_sim STATIC simulators.cpp)
target_link_libraries(granval_sim PUBLIC granval_sim_core PRIVATE granval_options)
foreach(method ${GRANVAL_SIMULATORS})
  target_link_libraries(granval_sim PUBLIC granval_${method})
  string(TOUPPER ${method} M)
  target_compile_definitions(granval_sim PRIVATE GRANVAL_HAVE_${M}=1)
endforeach()
message(STATUS "granval simulators: ${GRANVAL_SIMULATORS}")

# Tests of each part (granval_tests: <part>/tests/*.cpp unit, tests/validation, tests/release).
foreach(part core dsmc edmd)
  granval_tests(NAME granval_${part} DIR ${CMAKE_CURRENT_SOURCE_DIR}/${part}
                LIBS granval_sim granval_sim_testing granval_theory)
endforeach()
