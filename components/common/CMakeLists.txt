# edgefly_types: the Eigen-only domain types every core uses (no DDS).
add_library(edgefly_types INTERFACE)
add_library(edgefly::types ALIAS edgefly_types)
target_include_directories(edgefly_types INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_types INTERFACE edgefly::wire_names Eigen3::Eigen)

# edgefly_params: the declared-once configuration schema (YAML stays private).
add_library(edgefly_params STATIC src/params.cpp)
add_library(edgefly::params ALIAS edgefly_params)
target_include_directories(edgefly_params PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_params PRIVATE yaml-cpp edgefly_warnings)
set_target_properties(edgefly_params PROPERTIES POSITION_INDEPENDENT_CODE ON)

# edgefly_host_id: which kernel (hence which clock) a stamp came from; used by cores and nodes.
add_library(edgefly_host_id STATIC src/host_id.cpp)
add_library(edgefly::host_id ALIAS edgefly_host_id)
target_include_directories(edgefly_host_id PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_host_id PRIVATE edgefly_warnings)

# edgefly_convert: the wire contract, every IDL message <-> its domain type (both directions, one
# file). Generated message types only, no DDS entities: the per-cycle allocation tests build it.
add_library(edgefly_convert STATIC src/convert.cpp)
add_library(edgefly::convert ALIAS edgefly_convert)
target_include_directories(edgefly_convert PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_convert PUBLIC edgefly::types edgefly::msgs PRIVATE edgefly_warnings)

# edgefly_common: DDS plumbing, clocks, metrics/HTTP and the app frame (with the conversions).
add_library(edgefly_common STATIC src/dds.cpp src/clock.cpp src/metrics.cpp src/app.cpp src/security.cpp)
add_library(edgefly::common ALIAS edgefly_common)
target_include_directories(edgefly_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(edgefly_common PRIVATE EDGEFLY_VERSION="${PROJECT_VERSION}")
target_link_libraries(edgefly_common
  PUBLIC edgefly::types edgefly::convert edgefly::params edgefly::host_id edgefly::msgs fastrtps fastcdr CLI11::CLI11 spdlog::spdlog Threads::Threads
  PRIVATE PkgConfig::httplib edgefly_warnings)
# security.cpp: start-up checks of the DDS Security material (OpenSSL C API, signed XML via tinyxml2).
find_package(OpenSSL REQUIRED)
target_link_libraries(edgefly_common PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2)
