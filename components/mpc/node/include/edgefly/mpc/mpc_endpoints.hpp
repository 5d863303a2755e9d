// The DDS endpoints of one vehicle's MPC, declared once: edgefly-mpc owns one set, edgefly-mpc-fleet
// one per vehicle. What flows between them is MpcCycle's (mpc_cycle.hpp); the executables create the
// endpoints (topics, QoS and locking are theirs) and tear them down.
#pragma once

#include "edgefly/common/message_io.hpp"

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace edgefly::mpc {

struct MpcEndpoints {
  std::unique_ptr<dds::MpcCommandWriter> cmd_writer;
  std::unique_ptr<dds::MpcDiagnosticsWriter> diag_writer;  // null: no diagnostics (edgefly-mpc-fleet's option)
  std::unique_ptr<dds::OdometryReader> odom_reader;
  std::unique_ptr<dds::ReferenceReader> ref_reader;
  std::unique_ptr<dds::LoopTimingReader> timing_reader;  // the relay's RTT: the delay to compensate
  std::unique_ptr<dds::RelayStatusReader> status_reader;  // what the vehicle flew; null without the grant

  /// Subscribes the relay's status (the applied-input feedback). Optional: a PKI made before this
  /// reader existed may not grant the topic; then there is no reader, the MPC predicts with every plan
  /// sent, as before, and the returned text says why (the caller logs it).
  std::optional<std::string> read_relay_status(dds::Participant& p, const std::string& topic,
                                               dds::RelayStatusReader::Callback on_status) {
    try {
      status_reader = std::make_unique<dds::RelayStatusReader>(p, topic, dds::Qos::status(), std::move(on_status));
      return std::nullopt;
    } catch (const std::runtime_error& e) {
      return std::string(e.what()) +
             ": predicting without the relay's applied-input feedback (with DDS Security, re-run scripts/make-pki: "
             "the mpc roles subscribe rt/*/relay/status)";
    }
  }

  /// Readers first at shutdown: no listener may run into a vehicle's state while it is torn down.
  void reset_readers() {
    odom_reader.reset();
    ref_reader.reset();
    timing_reader.reset();
    status_reader.reset();
  }
};

}  // namespace edgefly::mpc
