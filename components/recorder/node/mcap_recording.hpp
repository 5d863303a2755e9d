// flight.mcap: the recorder's MCAP file of a run, beside the CSVs. One channel per recorded topic,
// as ROS 2 tools name them (topic "/uav1/odometry", schema "nav_msgs/msg/Odometry" in ros2msg
// generated from idl/, message encoding cdr, the publisher's QoS as rosbag2's offered_qos_profiles),
// and every sample's serialized bytes as received from DDS: no re-encoding (docs/foxglove.md).
#pragma once

#include "edgefly/common/dds.hpp"
#include "edgefly/common/mcap_writer.hpp"
#include "edgefly/common/params.hpp"
#include "edgefly/common/vehicle_topics.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>

namespace edgefly::recorder {

struct McapConfig {
  bool enabled = true;
  std::string file = "flight.mcap";   // in the run folder
  std::string compression = "zstd";   // zstd | none
  int chunk_size_kib = 1024;          // uncompressed chunk size: bounds the writer's memory (two chunks)
  double chunk_max_s = 1.0;           // a chunk is on disk at most this long after its first message
  void bind(params::Table& t);
};

/// The offered_qos_profiles text rosbag2 stores per channel (YAML list, rmw enum values as ints).
std::string offered_qos_yaml(const dds::Qos& qos);

class McapRecording {
 public:
  /// Opens dir/file (nothing when disabled). Throws std::runtime_error if it cannot be created.
  McapRecording(const std::filesystem::path& dir, const McapConfig& config, spdlog::logger& log);
  ~McapRecording();

  /// A channel for `topic` on DDS topic `dds_topic` (before its samples arrive); -1 when disabled.
  int add(const topics::VehicleTopic& topic, const std::string& dds_topic);
  /// Records one sample on `channel`. False once closed: the caller then leaves the sample out of
  /// its CSV too, so both hold the same samples. True when disabled, and after a write error (logged
  /// once): the file ends there, the CSVs go on. Thread-safe.
  bool record(int channel, const dds::SerializedSample& s, const dds::SampleMeta& meta);
  /// About once a second: a quiet stream's chunk still reaches the disk within chunk_max_s.
  void tick();
  /// Writes the index, summary and footer; logs what was written. Idempotent.
  void close();

 private:
  McapConfig config_;
  spdlog::logger& log_;
  std::filesystem::path path_;
  std::unique_ptr<mcap::Writer> writer_;
  std::atomic<bool> closed_{false};
  std::atomic<bool> logged_error_{false};
};

}  // namespace edgefly::recorder
