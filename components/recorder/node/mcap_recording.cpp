// flight.mcap of a run (see mcap_recording.hpp).
#include "mcap_recording.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/ros2_schema.hpp"

#include <yaml-cpp/yaml.h>

namespace edgefly::recorder {

void McapConfig::bind(params::Table& t) {
  t.add("mcap.enabled", &enabled, "also write the run as an MCAP file (Foxglove, ros2 bag; docs/foxglove.md)");
  t.add("mcap.file", &file, "MCAP file name in the run folder");
  t.add("mcap.compression", &compression, "chunk compression", {"zstd", "none"});
  t.add("mcap.chunk_size_kib", &chunk_size_kib, "uncompressed chunk size (the writer holds at most two)", 16, 65536);
  t.add("mcap.chunk_max_s", &chunk_max_s, "a chunk is written at most this long after its first message", 0.1, 60.0);
}

std::string offered_qos_yaml(const dds::Qos& q) {
  // rmw_qos_profile_t as rosbag2 (Humble and later read it) serializes it: history 1 keep-last,
  // reliability 1 reliable / 2 best-effort, durability 1 transient-local / 2 volatile, liveliness
  // 1 automatic / 3 manual-by-topic; durations {sec, nsec}, 0 = the default (none).
  const auto duration = [](YAML::Emitter& e, const char* key, double s) {
    const auto sec = static_cast<std::int64_t>(s);
    e << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << "sec" << YAML::Value << sec << YAML::Key
      << "nsec" << YAML::Value << static_cast<std::int64_t>((s - static_cast<double>(sec)) * 1e9) << YAML::EndMap;
  };
  YAML::Emitter e;
  e << YAML::BeginSeq << YAML::BeginMap;
  e << YAML::Key << "history" << YAML::Value << 1;
  e << YAML::Key << "depth" << YAML::Value << q.depth;
  e << YAML::Key << "reliability" << YAML::Value << (q.reliable ? 1 : 2);
  e << YAML::Key << "durability" << YAML::Value << (q.transient_local ? 1 : 2);
  duration(e, "deadline", q.deadline_s);
  duration(e, "lifespan", 0.0);
  e << YAML::Key << "liveliness" << YAML::Value << (q.liveliness_lease_s > 0 ? 3 : 1);
  duration(e, "liveliness_lease_duration", q.liveliness_lease_s);
  e << YAML::Key << "avoid_ros_namespace_conventions" << YAML::Value << false;
  e << YAML::EndMap << YAML::EndSeq;
  return std::string(e.c_str()) + "\n";
}

McapRecording::McapRecording(const std::filesystem::path& dir, const McapConfig& config, spdlog::logger& log)
    : config_(config), log_(log), path_(dir / config.file) {
  if (!config_.enabled) return;
  mcap::WriterOptions o;
  o.profile = "ros2";
  o.library = "edgefly-recorder";
  o.compression = mcap::compression_from_string(config_.compression);
  o.chunk_size_bytes = static_cast<std::size_t>(config_.chunk_size_kib) * 1024;
  o.chunk_max_s = config_.chunk_max_s;
  writer_ = std::make_unique<mcap::Writer>(path_.string(), o);
}

McapRecording::~McapRecording() { close(); }

int McapRecording::add(const topics::VehicleTopic& t, const std::string& dds_topic) {
  if (!writer_) return -1;
  const auto schema = writer_->add_schema(t.ros_type, "ros2msg", t.schema->definition);
  return writer_->add_channel(schema, ros2::ros_topic_name(dds_topic), "cdr",
                              {{"offered_qos_profiles", offered_qos_yaml(t.offered)}});
}

bool McapRecording::record(int channel, const dds::SerializedSample& s, const dds::SampleMeta& meta) {
  if (!writer_) return true;
  const auto log_ns = static_cast<std::uint64_t>(now_wall_ns());
  const auto publish_ns = meta.source_stamp_ns > 0 ? static_cast<std::uint64_t>(meta.source_stamp_ns) : log_ns;
  if (writer_->write(static_cast<std::uint16_t>(channel), static_cast<std::uint32_t>(meta.writer_sequence), log_ns,
                     publish_ns, s.data(), s.size()))
    return true;
  if (closed_.load()) return false;  // the end of the recording: in neither file
  // An I/O error (e.g. a full disk): flight.mcap ends here, the CSVs go on (they are the run's record).
  if (!logged_error_.exchange(true))
    log_.error("{}: {}; the MCAP file ends here (no index), the CSVs go on", path_.string(), writer_->error());
  return true;
}

void McapRecording::tick() {
  if (writer_) writer_->tick(static_cast<std::uint64_t>(now_wall_ns()));
}

void McapRecording::close() {
  if (!writer_ || closed_.exchange(true)) return;
  writer_->close();  // the writer stays: samples still arriving are refused (record() == false)
  const auto st = writer_->stats();
  if (!writer_->error().empty()) {
    log_.error("{}: {} ({} messages in {} chunks before it)", path_.string(), writer_->error(), st.messages, st.chunks);
  } else {
    log_.info("wrote {}: {} messages in {} chunks, {:.1f} MB ({}); open it in Foxglove (docs/foxglove.md)",
              path_.string(), st.messages, st.chunks, static_cast<double>(st.bytes) / 1e6, config_.compression);
  }
}

}  // namespace edgefly::recorder
