# Unit tests of the offline tools' cores (label unit): edgefly-identify.
add_executable(edgefly_tools_unit_tests test_identify.cpp)
target_link_libraries(edgefly_tools_unit_tests PRIVATE edgefly::identify_core edgefly::mpc_core GTest::gtest_main
  edgefly_warnings)
target_compile_options(edgefly_tools_unit_tests PRIVATE $<$<CONFIG:Debug>:-O2>)
gtest_discover_tests(edgefly_tools_unit_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit DISCOVERY_TIMEOUT 30)

# The same against the vehicle simulator core (needs the state_publisher component in the build).
if(TARGET edgefly::vehicle_core)
  add_executable(edgefly_tools_vehicle_tests test_identify_vehicle.cpp)
  target_link_libraries(edgefly_tools_vehicle_tests PRIVATE edgefly::identify_core edgefly::mpc_core
    edgefly::vehicle_core GTest::gtest_main edgefly_warnings)
  target_compile_definitions(edgefly_tools_vehicle_tests PRIVATE
    EDGEFLY_FIREFLY_URDF="${PROJECT_SOURCE_DIR}/bringup/urdf/firefly.urdf")
  gtest_discover_tests(edgefly_tools_vehicle_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit DISCOVERY_TIMEOUT 30)
endif()
