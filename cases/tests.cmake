# ctest registration of the validation cases (cases/README.md). Each case × method has a
# fixture test that simulates once and stores its profiles (<case>.<method>.run), and one test
# per rule that judges the stored result (<case>.<method>.<rule id>), so a failure names what
# broke. Sweep rules are tests that require the fixtures of every member. Labels: validation
# for the ci preset, release for the release preset (not run in CI).
# Rule ids and methods are read from the case files (lines `id = "…"`, `methods = […]`).

# The ci preset (cases/presets.toml): its cases, sweeps, methods and extra_runs.
set(GRANVAL_CI_CASES system_A system_B system_C system_D system_E system_F equilibrium
    homogeneous_cooling elastic_fourier lammps_vs_dsmc)
set(GRANVAL_CI_SWEEPS series_T10_a09)
set(GRANVAL_CI_METHODS dsmc)
set(GRANVAL_CI_EXTRA_RUNS system_E.edmd lammps_vs_dsmc.lammps)

# The case's rules as "<id>=<method>,<method>" ("<id>=" when the rule applies to every method),
# from the id and methods lines of each [[rules]] table (sweep files: the ids).
function(granval_case_rules file out)
  file(STRINGS ${file} lines REGEX "^(id|methods) *=|^\\[\\[rules\\]\\]")
  set(rules "")
  set(in_rule FALSE)
  foreach(l ${lines} "[[rules]]")
    if(l STREQUAL "[[rules]]")
      if(in_rule)
        list(APPEND rules "${id}=${ms}")
      endif()
      set(in_rule TRUE)
      set(id "")
      set(ms "")
    elseif(in_rule AND l MATCHES "^id *= *\"([^\"]+)\"")
      set(id ${CMAKE_MATCH_1})
    elseif(in_rule AND l MATCHES "^methods *=")
      string(REGEX MATCHALL "\"[a-z]+\"" q "${l}")
      string(REPLACE "\"" "" q "${q}")
      string(REPLACE ";" "," ms "${q}")
    endif()
  endforeach()
  set(${out} ${rules} PARENT_SCOPE)
endfunction()

# The case's methods: the first `methods = […]` line (later ones belong to [[rules]]).
function(granval_case_methods file out)
  file(STRINGS ${file} lines REGEX "^methods *=" LIMIT_COUNT 1)
  set(ms "")
  string(REGEX MATCHALL "\"[a-z]+\"" q "${lines}")
  foreach(m ${q})
    string(REPLACE "\"" "" m ${m})
    list(APPEND ms ${m})
  endforeach()
  set(${out} ${ms} PARENT_SCOPE)
endfunction()

# granval_register_cases(PRESET p LABEL l CASES … SWEEPS … [METHODS …] [EXTRA_RUNS case.method …])
# Methods not built in this tree (lammps without LAMMPS) get no tests. A cross-check rule test
# of a method other than dsmc also requires the case's dsmc fixture (its reference run).
function(granval_register_cases)
  cmake_parse_arguments(R "" "PRESET;LABEL" "CASES;SWEEPS;METHODS;EXTRA_RUNS" ${ARGN})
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
    set(keep "")
    foreach(m ${methods})
      if((NOT R_METHODS OR m IN_LIST R_METHODS OR "${c}.${m}" IN_LIST R_EXTRA_RUNS)
         AND TARGET granval_${m})
        list(APPEND keep ${m})
      endif()
    endforeach()
    set(methods ${keep})
    granval_case_rules(${file} ids)
    foreach(m ${methods})
      set(fx ${R_PRESET}.${c}.${m})
      set(needs ${fx})
      if(NOT m STREQUAL "dsmc" AND "dsmc" IN_LIST methods)
        list(APPEND needs ${R_PRESET}.${c}.dsmc)
      endif()
      add_test(NAME ${fx}.run COMMAND granval validate ${common} --cases ${c} --method ${m}
               --simulate-only --out ${out}/${c}.${m})
      set_tests_properties(${fx}.run PROPERTIES LABELS ${R_LABEL} FIXTURES_SETUP ${fx} TIMEOUT 1800)
      list(APPEND all_fixtures ${fx})
      foreach(rule ${ids})
        string(REGEX REPLACE "=.*" "" id "${rule}")
        string(REGEX REPLACE "^[^=]*=" "" rms "${rule}")
        string(REPLACE "," ";" rms "${rms}")
        if(rms AND NOT m IN_LIST rms)
          continue()  # the rule is for other methods
        endif()
        add_test(NAME ${fx}.${id} COMMAND granval validate ${common} --cases ${c} --method ${m}
                 --reuse-only --rules ${id} --no-theory --no-figures --out ${out}/${c}.${m}.${id})
        # A rule that is skipped (scoped to other presets, or no baseline yet) shows as skipped.
        set_tests_properties(${fx}.${id} PROPERTIES LABELS ${R_LABEL} FIXTURES_REQUIRED "${needs}"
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
    foreach(rule ${ids})
      string(REGEX REPLACE "=.*" "" id "${rule}")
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
                       SWEEPS ${GRANVAL_CI_SWEEPS} METHODS ${GRANVAL_CI_METHODS}
                       EXTRA_RUNS ${GRANVAL_CI_EXTRA_RUNS})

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
