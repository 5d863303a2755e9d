# edgefly_reference_core: trajectories, minimum-jerk splines, waypoint files, limit checks (Eigen/std only;
# yaml-cpp is used privately to read waypoint files).
add_library(edgefly_reference_core STATIC
  src/min_jerk.cpp
  src/waypoints.cpp
  src/trajectory.cpp
  src/validate.cpp
  src/reference_params.cpp)
add_library(edgefly::reference_core ALIAS edgefly_reference_core)
target_include_directories(edgefly_reference_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(edgefly_reference_core
  PUBLIC edgefly::types edgefly::params Eigen3::Eigen
  PRIVATE yaml-cpp edgefly_warnings)
install(TARGETS edgefly_reference_core ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
