// The link emulator node: forwards one vehicle's robot<->edge topics between two DDS domains through
// an emulated WiFi link (link_emulator::LinkModel in core/: delay distribution, jitter, heavy-tailed
// spikes, loss, bursts, scheduled and random outages), and measures its own added latency (how late
// each sample leaves compared with its scheduled delivery time).
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/link_emulator/link_model.hpp"

#include <memory>
#include <string>

namespace edgefly::link_emulator {

struct NodeConfig {
  int robot_domain_id = 0;   // domain of the robot-side components
  int edge_domain_id = 1;    // domain of the edge-side MPC
  int seed = 1;
  std::string output_json;   // "" = none; else the realized delays per topic, written at the end
  DirectionParams uplink;    // robot -> edge (odometry, reference, loop timing, relay status)
  DirectionParams downlink;  // edge -> robot (MPC command, diagnostics)
  OutageParams outages;      // random short outages of the whole link (both directions at once)
  NodeConfig();
  void bind(params::Table& t);
};

class LinkEmulatorNode {
 public:
  /// Creates the two participants (robot and edge domain) and one forwarder per topic.
  LinkEmulatorNode(app::Context& ctx, const NodeConfig& config);
  ~LinkEmulatorNode();
  LinkEmulatorNode(const LinkEmulatorNode&) = delete;
  LinkEmulatorNode& operator=(const LinkEmulatorNode&) = delete;

  /// Forwards until shutdown, then stops delivery, logs the realized delays and losses and writes
  /// output_json.
  void run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::link_emulator
