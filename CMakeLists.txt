# edgefly: a nonlinear MPC for an aerial robot, run on an edge computer and closed over Fast DDS.
cmake_minimum_required(VERSION 3.22)
project(edgefly VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EDGEFLY_BUILD_TESTS "Build the unit, integration and system tests" ON)
option(EDGEFLY_BUILD_BENCHMARKS "Build the benchmark executables" ON)
option(EDGEFLY_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(EDGEFLY_WERROR "Treat warnings as errors" OFF)

include(GNUInstallDirs)

# ---- dependencies: all from Debian 12 (scripts/setup installs them) ----------------------------
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(httplib REQUIRED IMPORTED_TARGET cpp-httplib)
# TinyXML 1: the URDF loader reads the file with the parser urdfdom uses (libtinyxml-dev).
pkg_check_modules(tinyxml REQUIRED IMPORTED_TARGET tinyxml)
find_package(Threads REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
# MCAP recordings: zstd chunks, CRC-32 from zlib. The Foxglove bridge: websocketpp on standalone asio.
find_package(ZLIB REQUIRED)
pkg_check_modules(zstd REQUIRED IMPORTED_TARGET GLOBAL libzstd)
find_package(websocketpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)

# ---- warnings, through one INTERFACE target --------------------------------------------------
add_library(edgefly_warnings INTERFACE)
target_compile_options(edgefly_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${EDGEFLY_WERROR}>:-Werror>)

# urdfdom's config exports plain variables; wrap them in one imported target.
if(NOT TARGET edgefly::urdfdom)
  add_library(edgefly::urdfdom INTERFACE IMPORTED)
  set_target_properties(edgefly::urdfdom PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${urdfdom_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${urdfdom_LIBRARIES}")
endif()

if(EDGEFLY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(EDGEFLY_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(idl)
add_subdirectory(components)
if(EDGEFLY_BUILD_TESTS)
  add_subdirectory(test)
endif()
