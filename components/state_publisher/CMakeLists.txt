# state_publisher: the simulated vehicle (replaces Gazebo + RotorS). The core library holds the
# URDF loader, rigid-body physics, onboard attitude controller and command admission; the DDS
# node and its main are in node/.
add_library(edgefly_vehicle_core STATIC
  core/src/urdf_loader.cpp
  core/src/multirotor_dynamics.cpp
  core/src/wind.cpp
  core/src/command_validation.cpp
  core/src/attitude_controller.cpp
  core/src/vehicle.cpp
  core/src/sim_params.cpp
  core/src/vehicle_config.cpp)
add_library(edgefly::vehicle_core ALIAS edgefly_vehicle_core)
target_include_directories(edgefly_vehicle_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>)
target_link_libraries(edgefly_vehicle_core
  PUBLIC edgefly::types edgefly::params Eigen3::Eigen
  PRIVATE edgefly::urdfdom PkgConfig::tinyxml edgefly_warnings)
set_target_properties(edgefly_vehicle_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS edgefly_vehicle_core ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The shipped airframes, next to the binaries that load them.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/bringup/urdf/ DESTINATION ${CMAKE_INSTALL_DATADIR}/edgefly/urdf
  FILES_MATCHING PATTERN "*.urdf")
add_subdirectory(node)
