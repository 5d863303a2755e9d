// edgefly-foxglove-bridge node: DDS raw readers -> per-client queues -> WebSocket (see bridge_node.hpp).
// Threads: the DDS listener threads only encode a frame and queue it; one asio thread runs the
// WebSocket server (handshakes, client messages, sending), woken by a post per queued frame batch
// and by a 20 ms timer that also finds stalled clients.
#include "bridge_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/ros2_schema.hpp"
#include "edgefly/common/vehicle_topics.hpp"
#include "edgefly/foxglove_bridge/protocol.hpp"

// ASIO_STANDALONE comes from the build (edgefly_websocketpp): websocketpp then uses ::asio.
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace edgefly::foxglove {

void BridgeConfig::bind(params::Table& t) {
  t.add("ws.address", &address,
        "WebSocket listening address: 127.0.0.1 = this host only; 0.0.0.0 exposes the vehicle's data to the network "
        "(no authentication; docs/foxglove.md)");
  t.add("ws.port", &port, "WebSocket port (Foxglove's default is 8765)", 1, 65535);
  t.add("topics", &topics, "comma-separated vehicle topics to offer (e.g. odometry,mpc/command); empty = all");
  t.add("client.max_queued_messages", &max_queued_messages,
        "per client: messages waiting to be sent; beyond it the oldest are dropped (counted)", 1, 1000000);
  t.add("client.max_queued_kib", &max_queued_kib, "per client: bytes waiting to be sent, in KiB; beyond it the oldest "
        "are dropped (counted)", 64, 1 << 20);
  t.add("client.stall_timeout_s", &stall_timeout_s,
        "disconnect a client that has taken nothing from its socket for this long while data waits", 0.5, 3600.0);
  t.add("dds.reader_depth", &reader_depth, "keep-last depth of the bridge's (best-effort) DDS readers", 1, 1000);
  t.rule([this]() -> std::optional<std::string> {
    std::stringstream ss(topics);
    for (std::string name; std::getline(ss, name, ',');) {
      if (name.empty()) continue;
      try {
        topics::vehicle_topic(name);
      } catch (const std::out_of_range& e) {
        return std::string("topics: ") + e.what();
      }
    }
    return std::nullopt;
  });
}

namespace {
using Server = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
// websocketpp's own send buffer: we hand it frames only while it holds less than this, so the
// bounded queue (ours) is where a slow client's backlog lives.
constexpr std::size_t kSocketBufferBytes = 1u << 20;
constexpr auto kDrainPeriod = std::chrono::milliseconds(20);
}  // namespace

struct BridgeNode::Impl {
  app::Context& ctx;
  BridgeConfig config;
  SessionLimits limits;
  std::vector<Channel> channels;
  std::set<std::uint32_t> channel_ids;
  std::string advertise_json;

  struct Client {
    explicit Client(const SessionLimits& l) : session(l) {}
    Session session;
    std::string peer;
    bool drain_posted = false;
    std::int64_t stalled_since_ns = 0;  // monotonic; 0 = not stalled
    std::uint64_t dropped_reported = 0;
  };
  std::mutex mutex;  // clients and their sessions
  std::map<Hdl, std::shared_ptr<Client>, std::owner_less<Hdl>> clients;

  Server server;
  std::unique_ptr<asio::steady_timer> timer;
  std::thread io_thread;
  std::atomic<bool> serving{false};
  std::vector<std::unique_ptr<dds::RawReader>> readers;

  metrics::Gauge& m_clients;
  metrics::Counter& m_sent;
  metrics::Counter& m_dropped;
  metrics::Counter& m_clients_dropped;
  std::vector<metrics::Counter*> m_received;
  app::RateLimitedLog drop_log{5.0};

  Impl(app::Context& c, const BridgeConfig& cfg)
      : ctx(c),
        config(cfg),
        m_clients(c.metrics().gauge("edgefly_bridge_clients", "connected Foxglove clients")),
        m_sent(c.metrics().counter("edgefly_bridge_messages_sent_total", "message frames handed to a client's socket")),
        m_dropped(c.metrics().counter("edgefly_bridge_messages_dropped_total",
                                      "message frames dropped because a client's queue was full")),
        m_clients_dropped(c.metrics().counter("edgefly_bridge_clients_dropped_total",
                                              "clients disconnected for reading nothing for client.stall_timeout_s")) {
    limits.max_queued_messages = static_cast<std::size_t>(config.max_queued_messages);
    limits.max_queued_bytes = static_cast<std::size_t>(config.max_queued_kib) * 1024;
    std::set<std::string> wanted;
    std::stringstream ss(config.topics);
    for (std::string name; std::getline(ss, name, ',');)
      if (!name.empty()) wanted.insert(name);
    for (const auto& t : topics::vehicle_topics()) {
      if (!wanted.empty() && !wanted.count(t.name)) continue;
      Channel ch;
      ch.id = static_cast<std::uint32_t>(channels.size() + 1);
      ch.topic = ros2::ros_topic_name(ctx.topic(t.name));
      ch.encoding = "cdr";
      ch.schema_name = t.ros_type;
      ch.schema = t.schema->definition;
      ch.schema_encoding = "ros2msg";
      channels.push_back(ch);
      channel_ids.insert(ch.id);
      m_received.push_back(&ctx.metrics().counter("edgefly_bridge_samples_received_total", "DDS samples received",
                                                   "topic=\"" + t.name + "\""));
    }
    advertise_json = advertise(channels);
    // Best-effort readers: they match every writer (reliable or not, volatile or transient) and send
    // no ACKNACKs, so watching the loop adds nothing to what its publishers do.
    dds::Qos qos;
    qos.depth = config.reader_depth;
    std::size_t i = 0;
    for (const auto& t : topics::vehicle_topics()) {
      if (!wanted.empty() && !wanted.count(t.name)) continue;
      const std::uint32_t id = channels[i].id;
      metrics::Counter* received = m_received[i];
      readers.push_back(std::make_unique<dds::RawReader>(
          ctx.participant(), ctx.topic(t.name), t.type, qos,
          [this, id, received](dds::SerializedSample& s, const dds::SampleMeta&) {
            received->inc();
            on_sample(id, s);
          }));
      ++i;
    }
    // Last: nothing after it can throw, so a started server thread is always joined by ~Impl.
    start_server();
  }

  ~Impl() {
    readers.clear();  // no more samples
    stop_server();
  }

  void start_server() {
    server.clear_access_channels(websocketpp::log::alevel::all);
    server.clear_error_channels(websocketpp::log::elevel::all);
    server.set_error_channels(websocketpp::log::elevel::fatal);
    server.init_asio();
    server.set_reuse_addr(true);
    server.set_validate_handler([this](Hdl h) { return validate(h); });
    server.set_open_handler([this](Hdl h) { on_open(h); });
    server.set_close_handler([this](Hdl h) { on_close(h); });
    server.set_fail_handler([this](Hdl h) { on_close(h); });
    server.set_message_handler([this](Hdl h, Server::message_ptr m) { on_message(h, m); });
    std::error_code ec;
    const auto address = asio::ip::make_address(config.address, ec);
    if (ec)
      throw params::ConfigError("ws.address: '" + config.address + "' is not an IP address (" + ec.message() +
                                "; e.g. 127.0.0.1, or 0.0.0.0 to expose it)");
    server.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(config.port)), ec);
    if (ec)
      throw std::runtime_error("cannot listen on " + config.address + ":" + std::to_string(config.port) + ": " +
                               ec.message() + " (another bridge running? choose another --set ws.port=...)");
    server.start_accept(ec);
    if (ec) throw std::runtime_error("cannot accept on " + config.address + ":" + std::to_string(config.port) + ": " + ec.message());
    timer = std::make_unique<asio::steady_timer>(server.get_io_service());
    arm_timer();
    io_thread = std::thread([this] {
      serving.store(true);
      try {
        server.run();
      } catch (const std::exception& e) {
        ctx.log().error("WebSocket server stopped: {}", e.what());
      }
      serving.store(false);
    });
  }

  void stop_server() {
    if (!io_thread.joinable()) return;
    asio::post(server.get_io_service(), [this] {
      std::error_code ec;
      server.stop_listening(ec);
      timer->cancel();
      std::vector<Hdl> hdls;
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& [h, c] : clients) hdls.push_back(h);
      }
      for (const auto& h : hdls) server.close(h, websocketpp::close::status::going_away, "bridge stopping", ec);
    });
    // Give the closing handshakes a moment, then stop the loop whatever the clients do.
    for (int i = 0; i < 50; ++i) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (clients.empty()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    server.stop();
    io_thread.join();
  }

  void arm_timer() {
    timer->expires_after(kDrainPeriod);
    timer->async_wait([this](const std::error_code& ec) {
      if (ec) return;  // cancelled: stopping
      drain_all();
      arm_timer();
    });
  }

  bool validate(Hdl h) {
    auto con = server.get_con_from_hdl(h);
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    ctx.log().warn("refused a WebSocket client from {}: it did not offer the subprotocol {}",
                   con->get_remote_endpoint(), kSubprotocol);
    con->set_status(websocketpp::http::status_code::bad_request);
    return false;
  }

  void on_open(Hdl h) {
    auto con = server.get_con_from_hdl(h);
    auto client = std::make_shared<Client>(limits);
    client->peer = con->get_remote_endpoint();
    std::size_t n = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      clients[h] = client;
      n = clients.size();
    }
    m_clients.set(static_cast<double>(n));
    std::error_code ec;
    server.send(h, server_info("edgefly-foxglove-bridge", std::to_string(now_wall_ns()),
                               {{"vehicle", ctx.ns()}, {"dds", ctx.participant().summary()}}),
                websocketpp::frame::opcode::text, ec);
    if (!ec) server.send(h, advertise_json, websocketpp::frame::opcode::text, ec);
    ctx.log().info("Foxglove client {} connected ({} client(s)); {} channels advertised", client->peer, n,
                   channels.size());
  }

  void on_close(Hdl h) {
    std::shared_ptr<Client> gone;
    std::size_t n = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto it = clients.find(h);
      if (it == clients.end()) return;
      gone = it->second;
      clients.erase(it);
      n = clients.size();
    }
    m_clients.set(static_cast<double>(n));
    ctx.log().info("Foxglove client {} disconnected ({} client(s) left; {} of its messages dropped while it was slow)",
                   gone->peer, n, gone->session.dropped());
  }

  void on_message(Hdl h, Server::message_ptr m) {
    std::vector<std::string> replies;
    if (m->get_opcode() != websocketpp::frame::opcode::text) {
      replies.push_back(status(StatusLevel::kWarning, "binary client messages (client publishing) are not supported"));
    } else {
      const ClientMessage msg = parse_client_message(m->get_payload());
      std::lock_guard<std::mutex> lock(mutex);
      auto it = clients.find(h);
      if (it == clients.end()) return;
      replies = it->second->session.apply(msg, channel_ids);
    }
    std::error_code ec;
    for (const auto& r : replies) server.send(h, r, websocketpp::frame::opcode::text, ec);
  }

  // DDS listener thread: one frame per subscribed client, queued; the asio thread sends.
  void on_sample(std::uint32_t channel, const dds::SerializedSample& s) {
    const auto now = static_cast<std::uint64_t>(now_wall_ns());
    std::lock_guard<std::mutex> lock(mutex);
    for (auto& [h, client] : clients) {
      const std::uint32_t* sub = client->session.subscription_of(channel);
      if (sub == nullptr) continue;
      std::string frame;
      message_data(*sub, now, s.data(), s.size(), frame);
      const auto before = client->session.dropped();
      client->session.enqueue(std::move(frame));
      if (const auto d = client->session.dropped() - before; d > 0) m_dropped.inc(d);
      if (!client->drain_posted) {
        client->drain_posted = true;
        asio::post(server.get_io_service(), [this, hdl = h] { drain(hdl); });
      }
    }
  }

  // asio thread: hands queued frames to websocketpp while its buffer has room.
  void drain(Hdl h) {
    std::error_code ec;
    auto con = server.get_con_from_hdl(h, ec);
    std::vector<std::string> frames;
    bool too_slow = false;
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto it = clients.find(h);
      if (it == clients.end()) return;
      Client& c = *it->second;
      c.drain_posted = false;
      if (ec || con->get_state() != websocketpp::session::state::open) return;
      std::size_t buffered = con->get_buffered_amount();
      std::string f;
      while (buffered < kSocketBufferBytes && c.session.dequeue(f)) {
        buffered += f.size();
        frames.push_back(std::move(f));
      }
      const bool waiting = c.session.queued_messages() > 0;
      const std::int64_t now = now_mono_ns();
      if (frames.empty() && waiting) {
        if (c.stalled_since_ns == 0) c.stalled_since_ns = now;
      } else {
        c.stalled_since_ns = 0;
      }
      if (c.session.dropped() > c.dropped_reported) {
        drop_log.warn(ctx.log(), "Foxglove client {} reads slower than the vehicle publishes: {} messages dropped so far",
                      c.peer, c.session.dropped());
        c.dropped_reported = c.session.dropped();
      }
      if (c.stalled_since_ns != 0 && ns_to_s(now - c.stalled_since_ns) > config.stall_timeout_s) {
        ctx.log().warn("disconnecting Foxglove client {}: it took nothing for {:.1f} s ({} messages dropped)", c.peer,
                       config.stall_timeout_s, c.session.dropped());
        m_clients_dropped.inc();
        c.stalled_since_ns = 0;
        too_slow = true;
      }
    }
    if (too_slow) {  // outside the lock: closing may call back into on_close
      server.close(h, websocketpp::close::status::policy_violation, "client too slow", ec);
      return;
    }
    for (const auto& f : frames) {
      server.send(h, f.data(), f.size(), websocketpp::frame::opcode::binary, ec);
      if (ec) return;  // closing; on_close removes it
      m_sent.inc();
    }
  }

  void drain_all() {
    std::vector<Hdl> hdls;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [h, c] : clients) hdls.push_back(h);
    }
    for (const auto& h : hdls) drain(h);
  }
};

BridgeNode::BridgeNode(app::Context& ctx, const BridgeConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}

BridgeNode::~BridgeNode() = default;

void BridgeNode::run() {
  auto& ctx = impl_->ctx;
  ctx.serve_http([this] {
    metrics::Health h;
    if (!impl_->serving.load()) {
      h.healthy = false;
      h.detail = "WebSocket server not running";
    }
    return h;
  });
  std::string names;
  for (const auto& c : impl_->channels) names += (names.empty() ? "" : " ") + c.topic;
  ctx.log().info("Foxglove WebSocket (foxglove.websocket.v1) on ws://{}:{} — open it in Foxglove: Open connection > "
                 "Foxglove WebSocket; channels: {}",
                 impl_->config.address, impl_->config.port, names);
  ctx.wait_for_shutdown();
}

}  // namespace edgefly::foxglove
