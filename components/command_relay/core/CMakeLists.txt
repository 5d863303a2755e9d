# edgefly_relay_core: command validation, plan playback, failsafe state machine, fallback position
# hold, input limiter and the Eq. 3 timing chain (Eigen/std only).
add_library(edgefly_relay_core STATIC
  src/loop_timing.cpp
  src/input_limiter.cpp
  src/fallback_controller.cpp
  src/command_validator.cpp
  src/relay.cpp
  src/relay_params.cpp)
add_library(edgefly::relay_core ALIAS edgefly_relay_core)
target_include_directories(edgefly_relay_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(edgefly_relay_core
  PUBLIC edgefly::types edgefly::params edgefly::host_id Eigen3::Eigen
  PRIVATE edgefly_warnings)
install(TARGETS edgefly_relay_core ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
