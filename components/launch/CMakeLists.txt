# edgefly-launch: the process launcher behind the README's main command.
#   edgefly_launch_core   launch-file parsing/validation, ${VAR} expansion, start order, exit policy,
#                         exec plans, line splitting: std + yaml-cpp, no processes (unit-tested)
#   edgefly_launch_runner the fork/exec/poll supervisor and the command-line driver (POSIX/Linux)
#   edgefly-launch        main: parses argv, calls run_launcher()
find_package(fmt REQUIRED)

add_library(edgefly_launch_core
  src/expand.cpp
  src/launch_file.cpp
  src/start_order.cpp
  src/exit_policy.cpp
  src/exec_plan.cpp
  src/output_lines.cpp)
add_library(edgefly::launch_core ALIAS edgefly_launch_core)
target_include_directories(edgefly_launch_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_launch_core PRIVATE yaml-cpp edgefly_warnings)

add_library(edgefly_launch_runner
  src/supervisor.cpp
  src/launcher.cpp)
add_library(edgefly::launch_runner ALIAS edgefly_launch_runner)
target_link_libraries(edgefly_launch_runner
  PUBLIC edgefly_launch_core
  PRIVATE fmt::fmt PkgConfig::httplib Threads::Threads edgefly_warnings)

add_executable(edgefly-launch src/main.cpp)
target_link_libraries(edgefly-launch PRIVATE edgefly_launch_runner CLI11::CLI11 edgefly_warnings)
set_target_properties(edgefly-launch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-launch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(EDGEFLY_BUILD_TESTS)
  # test/unit/CMakeLists.txt does not list `launch`, so the unit tests are added from here.
  include(GoogleTest)
  add_subdirectory(${PROJECT_SOURCE_DIR}/test/unit/launch ${CMAKE_CURRENT_BINARY_DIR}/test-unit)
  add_subdirectory(test)
endif()
