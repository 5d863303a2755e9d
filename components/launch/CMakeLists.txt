# edgefly-launch: the process launcher behind the README's main command (no DDS).
#   edgefly_launch_core   core/: launch-file parsing/validation, ${VAR} expansion, start order, exit
#                         policy, exec plans, line splitting: std + yaml-cpp, no processes
#                         (test/unit/launch)
#   edgefly_launch_runner node/: the fork/exec/poll supervisor and the command-line driver (POSIX/Linux)
#   edgefly-launch        node/main.cpp: parses argv, calls run_launcher() (test/integration/launch)
find_package(fmt REQUIRED)

add_library(edgefly_launch_core
  core/src/expand.cpp
  core/src/launch_file.cpp
  core/src/start_order.cpp
  core/src/exit_policy.cpp
  core/src/exec_plan.cpp
  core/src/output_lines.cpp)
add_library(edgefly::launch_core ALIAS edgefly_launch_core)
target_include_directories(edgefly_launch_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>)
target_link_libraries(edgefly_launch_core PRIVATE yaml-cpp edgefly_warnings)

add_library(edgefly_launch_runner
  node/supervisor.cpp
  node/launcher.cpp)
add_library(edgefly::launch_runner ALIAS edgefly_launch_runner)
target_include_directories(edgefly_launch_runner PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/node/include>)
target_link_libraries(edgefly_launch_runner
  PUBLIC edgefly_launch_core
  PRIVATE fmt::fmt PkgConfig::httplib Threads::Threads edgefly_warnings)

add_executable(edgefly-launch node/main.cpp)
target_link_libraries(edgefly-launch PRIVATE edgefly_launch_runner CLI11::CLI11 edgefly_warnings)
set_target_properties(edgefly-launch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-launch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
