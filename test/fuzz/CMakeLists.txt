# libFuzzer targets for the parsers and validators that face untrusted input (docs/resilience.md):
#   edgefly_fuzz_config_loader   params::Table::load_yaml_string with the MPC and relay schemas
#   edgefly_fuzz_urdf_loader     edgefly::vehicle::load_urdf_string
#   edgefly_fuzz_relay_commands  relay::CommandValidator / Relay::on_command, on_odometry, tick
# They are built only in a clang configure with EDGEFLY_BUILD_FUZZERS=ON (run_fuzzers.sh makes one
# in build-fuzz/, with -fsanitize=address,fuzzer-no-link on every library). The normal build only
# registers the ctest that runs that script.
if(EDGEFLY_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "EDGEFLY_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                        "(test/fuzz/run_fuzzers.sh does)")
  endif()
  function(edgefly_add_fuzzer name)
    add_executable(edgefly_fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(edgefly_fuzz_${name} PRIVATE ${ARGN} edgefly_warnings)
    target_compile_options(edgefly_fuzz_${name} PRIVATE -fsanitize=fuzzer,address -fno-omit-frame-pointer)
    target_link_options(edgefly_fuzz_${name} PRIVATE -fsanitize=fuzzer,address)
    set_target_properties(edgefly_fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  endfunction()
  edgefly_add_fuzzer(config_loader edgefly::params edgefly::mpc_core edgefly::relay_core)
  edgefly_add_fuzzer(urdf_loader edgefly::vehicle_core)
  edgefly_add_fuzzer(relay_commands edgefly::relay_core)
else()
  add_test(NAME system.fuzz COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzers.sh)
  # 3 builds' worth of compiling on a loaded 2-core machine, then 3 x FUZZ_SECONDS of fuzzing.
  set_tests_properties(system.fuzz PROPERTIES LABELS system TIMEOUT 1800)
endif()
