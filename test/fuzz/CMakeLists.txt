# libFuzzer targets for the parsers and validators that face untrusted input (docs/resilience.md):
#   edgefly_fuzz_config_loader   params::Table::load_yaml_string with the MPC and relay schemas
#   edgefly_fuzz_urdf_loader     edgefly::vehicle::load_urdf_string
#   edgefly_fuzz_relay_commands  relay::CommandValidator / Relay::on_command, on_odometry, tick
# They are built only in a clang configure with EDGEFLY_BUILD_FUZZERS=ON: build-san/ of
# scripts/run-sanitizers, where everything carries -fsanitize=address,undefined. There,
# ctest -L fuzz runs every input of regressions/<target>/ once (fuzz.regression.<target>.<file>) and
# each target from a fixed seed for a fixed number of runs (fuzz.<target>, run_fuzzers.sh): the same
# inputs every time (docs/sanitizers.md says how), so a red run means a code change. Open-ended: fuzz_long.sh.
# The normal build registers system.fuzz, which runs `scripts/run-sanitizers --fuzz`.
if(EDGEFLY_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "EDGEFLY_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                        "(scripts/run-sanitizers does)")
  endif()
  # Runs per target of the deterministic run, for about a minute for all three together on a quiet
  # 2-core machine. Measured on the shared VM under load from other builds (2026-12-18): 41 s, 42 s and
  # 37 s (config_loader 6000 runs at 60-150 exec/s, urdf_loader 60000, relay_commands 120000), 42 s of
  # CPU in all; every regression input under 1.1 s. The seed is arbitrary but fixed; run_fuzzers.sh
  # also removes the other sources of drift (address randomisation, -reload, argv and environment size).
  set(EDGEFLY_FUZZ_SEED 18 CACHE STRING "libFuzzer -seed of the deterministic fuzz run")
  set(runs_config_loader 6000)
  set(runs_urdf_loader 60000)
  set(runs_relay_commands 120000)
  add_custom_target(edgefly_fuzzers)
  # libFuzzer's coverage feedback (fuzzer-no-link: edge counters, comparison tracing) only in the code
  # the fuzzers explore: the config table, the relay core, the URDF loader and the MPC's and vehicle's
  # parameter schemas. Everywhere else it would slow the unit and integration tests of the same tree
  # (the MPC solves, the vehicle simulation) for nothing.
  target_compile_options(edgefly_params PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_options(edgefly_relay_core PRIVATE -fsanitize=fuzzer-no-link)
  set_source_files_properties(
    ${PROJECT_SOURCE_DIR}/components/state_publisher/core/src/urdf_loader.cpp
    ${PROJECT_SOURCE_DIR}/components/state_publisher/core/src/sim_params.cpp
    TARGET_DIRECTORY edgefly_vehicle_core PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/components/mpc/core/src/params.cpp
    TARGET_DIRECTORY edgefly_mpc_core PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  function(edgefly_add_fuzzer name)
    add_executable(edgefly_fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(edgefly_fuzz_${name} PRIVATE ${ARGN} edgefly_warnings)
    target_compile_options(edgefly_fuzz_${name} PRIVATE -fsanitize=fuzzer,address -fno-omit-frame-pointer)
    target_link_options(edgefly_fuzz_${name} PRIVATE -fsanitize=fuzzer,address)
    set_target_properties(edgefly_fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
    add_dependencies(edgefly_fuzzers edgefly_fuzz_${name})
    # Every input that once crashed, run once (no mutation): its own test, named after the file.
    file(GLOB regressions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
    foreach(input IN LISTS regressions)
      get_filename_component(file ${input} NAME)
      add_test(NAME fuzz.regression.${name}.${file} COMMAND edgefly_fuzz_${name} ${input})
      set_tests_properties(fuzz.regression.${name}.${file} PROPERTIES LABELS fuzz TIMEOUT 120)
    endforeach()
    add_test(NAME fuzz.${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzers.sh
      --build ${PROJECT_BINARY_DIR} --seed ${EDGEFLY_FUZZ_SEED} --runs ${runs_${name}} ${name})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
  endfunction()
  edgefly_add_fuzzer(config_loader edgefly::params edgefly::mpc_core edgefly::relay_core)
  edgefly_add_fuzzer(urdf_loader edgefly::vehicle_core)
  edgefly_add_fuzzer(relay_commands edgefly::relay_core)
else()
  add_test(NAME system.fuzz COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/run-sanitizers --fuzz)
  # A cold clang build of the fuzz targets' libraries on a 2-core machine, then about a minute of runs.
  set_tests_properties(system.fuzz PROPERTIES LABELS "system;sanitize" TIMEOUT 1800 SKIP_RETURN_CODE 77)
endif()
