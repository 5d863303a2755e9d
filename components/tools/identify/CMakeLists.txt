# edgefly-identify: the core library (CSV loading, alignment, the Ceres fit, MPC config I/O; no DDS)
# and the command-line tool (node/main.cpp: offline, so no DDS shell).
add_library(edgefly_identify_core STATIC
  core/src/recording.cpp
  core/src/alignment.cpp
  core/src/identify.cpp
  core/src/mpc_config.cpp)
add_library(edgefly::identify_core ALIAS edgefly_identify_core)
target_include_directories(edgefly_identify_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>)
target_link_libraries(edgefly_identify_core
  PUBLIC edgefly::mpc_core edgefly::params edgefly::types Eigen3::Eigen Ceres::ceres
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json edgefly_warnings)
# Thousands of autodiff windows per iteration: unoptimised it is 10x slower, even in Debug.
target_compile_options(edgefly_identify_core PRIVATE $<$<CONFIG:Debug>:-O2>)

add_executable(edgefly-identify node/main.cpp)
target_link_libraries(edgefly-identify PRIVATE edgefly::identify_core CLI11::CLI11 edgefly_warnings)
set_target_properties(edgefly-identify PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-identify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
