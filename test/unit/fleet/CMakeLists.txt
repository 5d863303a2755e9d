# The fleet executables' per-vehicle cycles, in process and without DDS: N VehicleSim (the fleet
# simulator's vehicle, relay and reference) closed through N MpcCycle (the fleet MPC's): no
# allocation per cycle (operator new and Eigen's heap, the libraries recompiled to check it).
if(TARGET edgefly::fleet_vehicle_sim AND TARGET edgefly::mpc_cycle)
  edgefly_add_alloc_test(edgefly_fleet_cycle_tests SOURCES test_fleet_cycle.cpp
    RECOMPILE edgefly::fleet_vehicle_sim edgefly::fleet_core edgefly::mpc_core edgefly::mpc_cycle
              edgefly::relay_core edgefly::relay_cycle edgefly::vehicle_core edgefly::reference_core edgefly::convert
    LINK nlohmann_json::nlohmann_json edgefly::urdfdom PkgConfig::tinyxml yaml-cpp)
  target_compile_definitions(edgefly_fleet_cycle_tests PRIVATE EDGEFLY_URDF="${PROJECT_SOURCE_DIR}/bringup/urdf/firefly.urdf")
endif()

# The fleet core: layout and phase rotation, deadline classification, the EDF queue (ordering,
# wake-up, close), CPU lists and placement (no DDS).
add_executable(edgefly_fleet_unit_tests fleet_core_test.cpp)
target_link_libraries(edgefly_fleet_unit_tests PRIVATE edgefly::fleet_core GTest::gtest_main edgefly_warnings)
gtest_discover_tests(edgefly_fleet_unit_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit DISCOVERY_TIMEOUT 30)
