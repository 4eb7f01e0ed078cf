# ctest registration of the validation cases (cases/README.md). Each case × method has a
# fixture test that simulates once and stores its profiles (<case>.<method>.run), and one test
# per rule that judges the stored result (<case>.<method>.<rule id>), so a failure names what
# broke. Sweep rules are tests that require the fixtures of every member. Labels: validation
# for the ci preset, release for the release preset (not run in CI).
# Rule ids and methods are read from the case files (lines `id = "…"`, `methods = […]`).

set(GRANVAL_CI_CASES system_A system_B system_C system_D system_E system_F equilibrium
    homogeneous_cooling elastic_fourier)
set(GRANVAL_CI_SWEEPS series_T10_a09)
set(GRANVAL_CI_METHODS dsmc)  # the ci preset's methods (cases/presets.toml)

function(granval_case_rules file out)
  file(STRINGS ${file} lines REGEX "^id *= *\"[^\"]+\"")
  set(ids "")
  foreach(l ${lines})
    string(REGEX REPLACE "^id *= *\"([^\"]+)\".*" "\\1" id "${l}")
    list(APPEND ids ${id})
  endforeach()
  set(${out} ${ids} PARENT_SCOPE)
endfunction()

function(granval_case_methods file out)
  file(STRINGS ${file} lines REGEX "^methods *=")
  set(ms "")
  foreach(l ${lines})
    string(REGEX MATCHALL "\"[a-z]+\"" q "${l}")
    foreach(m ${q})
      string(REPLACE "\"" "" m ${m})
      list(APPEND ms ${m})
    endforeach()
  endforeach()
  set(${out} ${ms} PARENT_SCOPE)
endfunction()

# granval_register_cases(PRESET p LABEL l CASES … SWEEPS … [METHODS …])
function(granval_register_cases)
  cmake_parse_arguments(R "" "PRESET;LABEL" "CASES;SWEEPS;METHODS" ${ARGN})
  set(lib ${PROJECT_SOURCE_DIR}/cases)
  set(out ${PROJECT_BINARY_DIR}/validation-${R_PRESET})
  set(common --preset ${R_PRESET} --library ${lib} --runs ${out}/runs
      --baselines ${PROJECT_SOURCE_DIR}/validation/baselines)
  add_test(NAME ${R_PRESET}.theory COMMAND granval validate --theory-only --no-figures
           --preset ${R_PRESET} --library ${lib} --out ${out}/theory)
  set_tests_properties(${R_PRESET}.theory PROPERTIES LABELS ${R_LABEL} TIMEOUT 60)
  set(all_fixtures "")
  foreach(c ${R_CASES})
    set(file ${lib}/${c}.toml)
    granval_case_methods(${file} methods)
    if(R_METHODS)
      set(keep "")
      foreach(m ${methods})
        if(m IN_LIST R_METHODS)
          list(APPEND keep ${m})
        endif()
      endforeach()
      set(methods ${keep})
    endif()
    granval_case_rules(${file} ids)
    foreach(m ${methods})
      set(fx ${R_PRESET}.${c}.${m})
      add_test(NAME ${fx}.run COMMAND granval validate ${common} --cases ${c} --method ${m}
               --simulate-only --out ${out}/${c}.${m})
      set_tests_properties(${fx}.run PROPERTIES LABELS ${R_LABEL} FIXTURES_SETUP ${fx} TIMEOUT 1800)
      list(APPEND all_fixtures ${fx})
      foreach(id ${ids})
        add_test(NAME ${fx}.${id} COMMAND granval validate ${common} --cases ${c} --method ${m}
                 --reuse-only --rules ${id} --no-theory --no-figures --out ${out}/${c}.${m}.${id})
        # A rule that is skipped (scoped to other presets, or no baseline yet) shows as skipped.
        set_tests_properties(${fx}.${id} PROPERTIES LABELS ${R_LABEL} FIXTURES_REQUIRED ${fx}
                             TIMEOUT 120 SKIP_REGULAR_EXPRESSION "0 pass, 0 fail, 0 known deviations, 1 skipped")
      endforeach()
    endforeach()
  endforeach()
  foreach(s ${R_SWEEPS})
    set(file ${lib}/sweeps/${s}.toml)
    file(STRINGS ${file} mline REGEX "^members *=")
    string(REGEX MATCHALL "\"[^\"]+\"" members "${mline}")
    string(REPLACE "\"" "" members "${members}")
    granval_case_rules(${file} ids)
    # A grid sweep (no named members) runs its members in one fixture.
    set(req "")
    if(NOT members)
      add_test(NAME ${R_PRESET}.${s}.run COMMAND granval validate ${common} --cases ${s}
               --simulate-only -j 2 --out ${out}/${s})
      set_tests_properties(${R_PRESET}.${s}.run PROPERTIES LABELS ${R_LABEL}
                           FIXTURES_SETUP ${R_PRESET}.${s} TIMEOUT 86400)
      set(req ${R_PRESET}.${s})
    endif()
    foreach(c ${members})
      foreach(m ${R_METHODS})
        list(APPEND req ${R_PRESET}.${c}.${m})
      endforeach()
    endforeach()
    foreach(id ${ids})
      # Sweep rule ids are judged on the sweep only (member rules have other ids).
      if(R_METHODS)
        list(GET R_METHODS 0 m)
        set(margs --method ${m})
      else()
        set(margs "")
      endif()
      add_test(NAME ${R_PRESET}.${s}.${id} COMMAND granval validate ${common} --cases ${s} ${margs}
               --reuse-only --rules ${id} --no-theory --no-figures --out ${out}/${s}.${id})
      set_tests_properties(${R_PRESET}.${s}.${id} PROPERTIES LABELS ${R_LABEL}
                           FIXTURES_REQUIRED "${req}" TIMEOUT 120)
    endforeach()
  endforeach()
  # The whole preset's report (table, results.h5, report.md, figures) from the stored runs.
  add_test(NAME ${R_PRESET}.report COMMAND granval validate ${common} --reuse-only
           --out ${out}/report)
  set_tests_properties(${R_PRESET}.report PROPERTIES LABELS ${R_LABEL}
                       FIXTURES_REQUIRED "${all_fixtures}" TIMEOUT 300)
endfunction()

granval_register_cases(PRESET ci LABEL validation CASES ${GRANVAL_CI_CASES}
                       SWEEPS ${GRANVAL_CI_SWEEPS} METHODS ${GRANVAL_CI_METHODS})

file(GLOB release_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/*.toml)
set(release_cases "")
foreach(f ${release_files})
  get_filename_component(n ${f} NAME_WE)
  if(NOT n STREQUAL "presets")
    list(APPEND release_cases ${n})
  endif()
endforeach()
file(GLOB release_sweep_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/sweeps/*.toml)
set(release_sweeps "")
foreach(f ${release_sweep_files})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND release_sweeps ${n})
endforeach()
granval_register_cases(PRESET release LABEL release CASES ${release_cases}
                       SWEEPS ${release_sweeps} METHODS dsmc edmd lammps)
