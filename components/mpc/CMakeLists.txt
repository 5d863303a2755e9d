# edgefly MPC: the core library (model, Eq. 2 problem, riccati and ceres backends, controller,
# --solve-once, the input gate and what a solve sends) and its benchmark. The DDS node lives in node/
add_library(edgefly_mpc_core STATIC
  core/src/params.cpp
  core/src/problem.cpp
  core/src/riccati_solver.cpp
  core/src/ceres_solver.cpp
  core/src/solver.cpp
  core/src/controller.cpp
  core/src/solve_once.cpp
  core/src/rtt_filter.cpp
  core/src/input_gate.cpp
  core/src/command_output.cpp)
add_library(edgefly::mpc_core ALIAS edgefly_mpc_core)
target_include_directories(edgefly_mpc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(edgefly_mpc_core
  PUBLIC edgefly::types edgefly::params Eigen3::Eigen Ceres::ceres
  PRIVATE edgefly::stats nlohmann_json::nlohmann_json edgefly_warnings)
# The solver runs at 100 Hz with a sub-millisecond budget: never build it unoptimised, even in Debug.
target_compile_options(edgefly_mpc_core PRIVATE $<$<CONFIG:Debug>:-O2>)
set_target_properties(edgefly_mpc_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS edgefly_mpc_core ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/include/edgefly DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The benchmark's realistic plant and references come from the state_publisher and
# reference_generator cores, its config reader from tools (edgefly::identify_core), its statistics
# from common (edgefly::stats).
if(EDGEFLY_BUILD_BENCHMARKS AND "state_publisher" IN_LIST EDGEFLY_COMPONENTS
   AND "reference_generator" IN_LIST EDGEFLY_COMPONENTS AND "tools" IN_LIST EDGEFLY_COMPONENTS)
  add_subdirectory(bench)
endif()
# The DDS node (edgefly-mpc) over edgefly::common.
add_subdirectory(node)
