# The clock-offset harness (issue 16): libedgefly-clock-shim.so gives the unmodified robot-side
# executables a second host's wall clock (clock_shim.cpp says what it intercepts and why);
# edgefly-clock-shim-probe checks it from inside a process it is preloaded into.
add_library(edgefly-clock-shim SHARED clock_shim.cpp)
target_link_libraries(edgefly-clock-shim PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_options(edgefly-clock-shim PRIVATE -fno-exceptions -fvisibility=default)
set_target_properties(edgefly-clock-shim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib PREFIX lib)

add_executable(edgefly-clock-shim-probe probe.cpp)
target_link_libraries(edgefly-clock-shim-probe PRIVATE Threads::Threads edgefly_warnings)
set_target_properties(edgefly-clock-shim-probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The shim's own tests (one process, no DDS): +5 s; -3600 s with 200 ppm drift from an anchor years
# back (the drift term is then ~5 h: the formula is checked to the microsecond) and a second host's
# boot id; and the probe without the shim, which must fail (it can tell a shifted clock from a real one).
set(shim $<TARGET_FILE:edgefly-clock-shim>)
add_test(NAME unit.clock_shim.offset COMMAND edgefly-clock-shim-probe)
set_tests_properties(unit.clock_shim.offset PROPERTIES LABELS unit TIMEOUT 60
  ENVIRONMENT "LD_PRELOAD=${shim};EDGEFLY_CLOCK_OFFSET_S=5")
add_test(NAME unit.clock_shim.drift COMMAND edgefly-clock-shim-probe)
set_tests_properties(unit.clock_shim.drift PROPERTIES LABELS unit TIMEOUT 60
  ENVIRONMENT "LD_PRELOAD=${shim};EDGEFLY_CLOCK_OFFSET_S=-3600;EDGEFLY_CLOCK_DRIFT_PPM=200;EDGEFLY_CLOCK_ANCHOR_NS=1700000000000000000;EDGEFLY_CLOCK_BOOT_ID=robot-host-boot-id")
add_test(NAME unit.clock_shim.without_preload COMMAND edgefly-clock-shim-probe)
set_tests_properties(unit.clock_shim.without_preload PROPERTIES LABELS unit TIMEOUT 60 WILL_FAIL TRUE
  ENVIRONMENT "EDGEFLY_CLOCK_OFFSET_S=5;EDGEFLY_CLOCK_BOOT_ID=robot-host-boot-id")
