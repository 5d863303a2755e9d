# edgefly_types: the Eigen-only domain types every core uses (no DDS).
add_library(edgefly_types INTERFACE)
add_library(edgefly::types ALIAS edgefly_types)
target_include_directories(edgefly_types INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_types INTERFACE edgefly::wire_names Eigen3::Eigen)

# edgefly_params: the declared-once configuration schema (YAML and JSON stay private; both are
# written through their libraries, yaml-cpp's emitter and nlohmann, never by hand).
add_library(edgefly_params STATIC src/params.cpp)
add_library(edgefly::params ALIAS edgefly_params)
target_include_directories(edgefly_params PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_params PRIVATE yaml-cpp nlohmann_json::nlohmann_json edgefly_warnings)
set_target_properties(edgefly_params PROPERTIES POSITION_INDEPENDENT_CODE ON)

# edgefly_stats: summary statistics and the one percentile implementation (NaN over no sample; no DDS).
add_library(edgefly_stats STATIC src/stats.cpp)
add_library(edgefly::stats ALIAS edgefly_stats)
target_include_directories(edgefly_stats PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# nlohmann (header-only): stats_json.hpp, the JSON shape of a Stats in every run file.
target_link_libraries(edgefly_stats PUBLIC nlohmann_json::nlohmann_json PRIVATE edgefly_warnings)
set_target_properties(edgefly_stats PROPERTIES POSITION_INDEPENDENT_CODE ON)

# edgefly_host_id: which kernel (hence which clock) a stamp came from; used by cores and nodes.
add_library(edgefly_host_id STATIC src/host_id.cpp)
add_library(edgefly::host_id ALIAS edgefly_host_id)
target_include_directories(edgefly_host_id PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_host_id PRIVATE edgefly_warnings)

# edgefly_idl_msg + edgefly-idl2msg: IDL -> ROS 2 .msg, run at build time over idl/ (the schemas
# of MCAP recordings and the Foxglove bridge; the IDL stays the one source of truth).
add_library(edgefly_idl_msg STATIC src/idl_msg.cpp)
add_library(edgefly::idl_msg ALIAS edgefly_idl_msg)
target_include_directories(edgefly_idl_msg PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_idl_msg PRIVATE edgefly_warnings)
add_executable(edgefly-idl2msg tools/idl2msg_main.cpp)
target_link_libraries(edgefly-idl2msg PRIVATE edgefly::idl_msg edgefly_warnings)
file(GLOB_RECURSE edgefly_idl_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/*.idl)
set(ros2_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
add_custom_command(
  OUTPUT ${ros2_gen}/ros2_schemas.cpp
  COMMAND edgefly-idl2msg --cpp ${ros2_gen}/ros2_schemas.cpp --msg-dir ${ros2_gen}/msg ${edgefly_idl_files}
  DEPENDS edgefly-idl2msg ${edgefly_idl_files}
  COMMENT "edgefly-idl2msg: ROS 2 .msg schemas from idl/"
  VERBATIM)
# edgefly_ros2: ROS 2 type/topic names and the generated schemas (no DDS).
add_library(edgefly_ros2 STATIC src/ros2_schema.cpp ${ros2_gen}/ros2_schemas.cpp)
add_library(edgefly::ros2 ALIAS edgefly_ros2)
target_include_directories(edgefly_ros2 PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_ros2 PRIVATE edgefly_warnings)
# The generated .msg files, for building a ROS 2 package of edgefly's own types (docs/foxglove.md).
install(DIRECTORY ${ros2_gen}/msg/ DESTINATION ${CMAKE_INSTALL_DATADIR}/edgefly/msg)

# edgefly_mcap: the MCAP file writer (zstd chunks, indexes, summary; no DDS).
add_library(edgefly_mcap STATIC src/mcap_writer.cpp)
add_library(edgefly::mcap ALIAS edgefly_mcap)
target_include_directories(edgefly_mcap PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_mcap PUBLIC Threads::Threads PRIVATE PkgConfig::zstd ZLIB::ZLIB edgefly_warnings)

# edgefly_security: start-up checks of the DDS Security material (OpenSSL C API, signed XML via
# tinyxml2; no DDS header), called by edgefly_common's participant factory and unit-tested alone.
find_package(OpenSSL REQUIRED)
add_library(edgefly_security STATIC src/security.cpp)
add_library(edgefly::security ALIAS edgefly_security)
target_include_directories(edgefly_security PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_security PUBLIC edgefly::params PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2 edgefly_warnings)
# edgefly-check-pki: the same checks over a whole folder, every role (scripts/check-pki runs it).
add_executable(edgefly-check-pki tools/check_pki_main.cpp)
target_link_libraries(edgefly-check-pki PRIVATE edgefly::security CLI11::CLI11 edgefly_warnings)
set_target_properties(edgefly-check-pki PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-check-pki RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# edgefly_convert: the wire contract, every IDL message <-> its domain type (both directions, one
# file). Generated message types only, no DDS entities: the per-cycle allocation tests build it.
add_library(edgefly_convert STATIC src/convert.cpp)
add_library(edgefly::convert ALIAS edgefly_convert)
target_include_directories(edgefly_convert PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_convert PUBLIC edgefly::types edgefly::msgs PRIVATE edgefly_warnings)

# edgefly_common: DDS plumbing, clocks, metrics/HTTP, the app frame and message conversion.
add_library(edgefly_common STATIC src/dds.cpp src/fastdds_auth_guard.cpp src/clock.cpp src/metrics.cpp src/app.cpp src/vehicle_topics.cpp)
add_library(edgefly::common ALIAS edgefly_common)
target_include_directories(edgefly_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(edgefly_common PRIVATE EDGEFLY_VERSION="${PROJECT_VERSION}")
target_link_libraries(edgefly_common
  PUBLIC edgefly::types edgefly::convert edgefly::params edgefly::host_id edgefly::ros2 edgefly::msgs fastrtps fastcdr CLI11::CLI11 spdlog::spdlog Threads::Threads
  PRIVATE PkgConfig::httplib edgefly::security ${CMAKE_DL_LIBS} edgefly_warnings)
# The Fast DDS 2.9.1 security race guard (include/edgefly/common/fastdds_auth_guard.hpp): every
# executable exports the guard's seven definitions, so libfastrtps's calls reach them.
target_link_options(edgefly_common INTERFACE
  "LINKER:--export-dynamic-symbol=_ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE"
  "LINKER:--export-dynamic-symbol=_ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_20ParticipantProxyDataE"
  "LINKER:--export-dynamic-symbol=_ZN8eprosima8fastrtps4rtps8security15SecurityManager21register_local_readerERKNS1_6GUID_tERKNS1_14PropertyPolicyERNS2_26EndpointSecurityAttributesE"
  "LINKER:--export-dynamic-symbol=_ZN8eprosima8fastrtps4rtps8security15SecurityManager21register_local_writerERKNS1_6GUID_tERKNS1_14PropertyPolicyERNS2_26EndpointSecurityAttributesE"
  "LINKER:--export-dynamic-symbol=_ZNK8eprosima8fastrtps4rtps8security15SecurityManager22decode_rtps_submessageERNS1_12CDRMessage_tES5_RKNS1_12GuidPrefix_tE"
  "LINKER:--export-dynamic-symbol=_ZN8eprosima8fastrtps4rtps8security15SecurityManager18remove_participantERKNS1_20ParticipantProxyDataE"
  "LINKER:--export-dynamic-symbol=_ZN8eprosima8fastrtps4rtps8security15SecurityManager34remove_discovered_participant_infoERKSt10unique_ptrINS3_25DiscoveredParticipantInfo18AuthenticationInfoESt14default_deleteIS6_EE")
