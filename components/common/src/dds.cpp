// Participant factory and QoS mapping (see dds.hpp).
#include "edgefly/common/dds.hpp"
#include "edgefly/common/fastdds_auth_guard.hpp"

#include "edgefly/common/security.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <vector>

namespace edgefly::dds {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

void ParticipantOptions::bind(params::Table& t) {
  t.add("dds.domain_id", &domain_id, "DDS domain id (like ROS_DOMAIN_ID)", 0, 232);
  t.add("dds.transport", &transport,
        "transports: default (XML profile from FASTRTPS_DEFAULT_PROFILES_FILE, else shared memory + UDPv4), "
        "shm+udp, udp (UDPv4 only, e.g. across containers without ipc: host)",
        {"default", "shm+udp", "udp"});
  t.add("dds.discovery", &discovery,
        "discovery: auto (client of discovery_servers or ROS_DISCOVERY_SERVER if set, else simple multicast), "
        "simple, client, super_client",
        {"auto", "simple", "client", "super_client"});
  t.add("dds.discovery_servers", &discovery_servers,
        "Fast DDS discovery servers 'host:port;host:port' (position = server id, as ROS_DISCOVERY_SERVER)");
  t.add("dds.security_dir", &security_dir,
        "folder with DDS Security material (scripts/make-pki); empty = env EDGEFLY_SECURITY_DIR, else off; "
        "'none' = off");
  t.add("dds.interfaces", &interfaces,
        "IPv4 addresses (comma-separated) the UDP transport may use, e.g. 127.0.0.1 to keep DDS on this host; "
        "empty = env EDGEFLY_DDS_INTERFACES, else every interface. A discovery server must then listen on one "
        "of them (not 0.0.0.0, which announces the host's other addresses)");
  // A participant that starts after the others hears an older one only at that one's next
  // announcement (Fast DDS 2.9.1, simple discovery: about half the late joiners waited the whole
  // 3 s period in docs/dds.md's measurement); the period bounds that wait.
  t.add("dds.announcement_period_s", &announcement_period_s,
        "participant announcement period [s], the longest a component started later waits to hear an older one; "
        "0 = the XML profile's value (Fast DDS default 3 s)",
        0.0, 60.0);
  t.add("dds.security_role", &security_role, "identity (certificate) to use from security_dir; empty = component role");
  t.rule([this]() -> std::optional<std::string> {
    if ((discovery == "client" || discovery == "super_client") && discovery_servers.empty() &&
        std::getenv("ROS_DISCOVERY_SERVER") == nullptr)
      return "dds.discovery: '" + discovery +
             "' needs dds.discovery_servers or ROS_DISCOVERY_SERVER (e.g. 127.0.0.1:11811)";
    return std::nullopt;
  });
}

std::string topic_name(const std::string& ns, const std::string& name) {
  return ns.empty() ? "rt/" + name : "rt/" + ns + "/" + name;
}

namespace {

// dds.interfaces, else env EDGEFLY_DDS_INTERFACES: "a, b" -> {"a", "b"}; empty = every interface.
std::vector<std::string> interface_list(const ParticipantOptions& o) {
  std::string text = o.interfaces;
  if (text.empty() && std::getenv("EDGEFLY_DDS_INTERFACES")) text = std::getenv("EDGEFLY_DDS_INTERFACES");
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) continue;
    if (!eprosima::fastrtps::rtps::IPLocator::isIPv4(item))
      throw params::ConfigError("dds.interfaces: '" + item + "' is not an IPv4 address (from '" + text +
                                "'; e.g. 127.0.0.1 to keep DDS on this host, or empty for every interface)");
    out.push_back(item);
  }
  return out;
}

void apply_transport(const ParticipantOptions& o, const std::vector<std::string>& interfaces,
                     fdds::DomainParticipantQos& qos) {
  auto udp = [&] {
    auto d = std::make_shared<rtps::UDPv4TransportDescriptor>();
    d->interfaceWhiteList = interfaces;
    return d;
  };
  auto& t = qos.transport();
  if (o.transport == "default") {
    if (interfaces.empty()) return;
    if (!t.use_builtin_transports) {
      // An XML profile chose the transports: keep them, restrict its UDPv4 ones.
      for (auto& d : t.user_transports)
        if (auto* u = dynamic_cast<rtps::UDPv4TransportDescriptor*>(d.get())) u->interfaceWhiteList = interfaces;
      return;
    }
  }
  t.use_builtin_transports = false;
  t.user_transports.clear();
  if (o.transport != "udp") t.user_transports.push_back(std::make_shared<rtps::SharedMemTransportDescriptor>());
  t.user_transports.push_back(udp());
}

void apply_discovery(const ParticipantOptions& o, fdds::DomainParticipantQos& qos) {
  std::string servers = o.discovery_servers;
  if (servers.empty() && std::getenv("ROS_DISCOVERY_SERVER")) servers = std::getenv("ROS_DISCOVERY_SERVER");
  auto& dc = qos.wire_protocol().builtin.discovery_config;
  if (o.announcement_period_s > 0.0) {
    const double lease_s = dc.leaseDuration.seconds + dc.leaseDuration.nanosec * 1e-9;
    if (o.announcement_period_s >= lease_s) {
      std::ostringstream msg;
      msg << "dds.announcement_period_s: " << o.announcement_period_s
          << " s is not shorter than the participant lease duration (" << lease_s
          << " s, from the XML profile or Fast DDS's default): remote participants would drop this one between "
             "announcements; choose a shorter period";
      throw params::ConfigError(msg.str());
    }
    dc.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(o.announcement_period_s);
  }
  if (o.discovery == "simple" || (o.discovery == "auto" && servers.empty())) {
    dc.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE;
    // Fast DDS 2.9 turns a SIMPLE participant into a CLIENT of ROS_DISCOVERY_SERVER when that
    // variable is set (RTPSDomainImpl::clientServerEnvironmentCreationOverride): "simple" asked for
    // explicitly must win, e.g. with DDS Security, whose discovery server aborts on 2.9.1
    // (docs/security.md). Runs on the creating thread before the participant exists.
    if (o.discovery == "simple") ::unsetenv("ROS_DISCOVERY_SERVER");
    return;
  }
  rtps::RemoteServerList_t list;
  if (!rtps::load_environment_server_info(servers, list))
    throw params::ConfigError("dds.discovery_servers: cannot parse '" + servers +
                              "' (expected host:port;host:port, e.g. 127.0.0.1:11811)");
  dc.discoveryProtocol = o.discovery == "client" ? eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT
                                                 : eprosima::fastrtps::rtps::DiscoveryProtocol_t::SUPER_CLIENT;
  dc.m_DiscoveryServers = list;
}

// The security folder: dds.security_dir, else env EDGEFLY_SECURITY_DIR; "none" turns security off
// even when the environment sets it (e.g. a test that plays an unauthenticated participant).
std::string security_dir(const ParticipantOptions& o) {
  std::string dir = o.security_dir;
  if (dir.empty() && std::getenv("EDGEFLY_SECURITY_DIR")) dir = std::getenv("EDGEFLY_SECURITY_DIR");
  return dir == "none" ? std::string() : dir;
}

void apply_security(const ParticipantOptions& o, const std::string& role, fdds::DomainParticipantQos& qos) {
  namespace fs = std::filesystem;
  auto& props = qos.properties().properties();
  const std::string dir_opt = security_dir(o);
  std::string context = "properties of the XML profile (FASTRTPS_DEFAULT_PROFILES_FILE)";
  if (!dir_opt.empty()) {
    const fs::path dir = fs::absolute(dir_opt);
    const std::string who = o.security_role.empty() ? role : o.security_role;
    context = "dds.security_dir=" + dir_opt + ", role " + who;
    // The folder replaces any security properties of an XML profile, so one source decides.
    props.erase(std::remove_if(props.begin(), props.end(),
                               [](const auto& p) { return p.name().rfind("dds.sec.", 0) == 0; }),
                props.end());
    // Missing files are reported by the checks below, all at once and with the fix.
    const security::Material files = security::material_in(dir.string(), who);
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", files.identity_ca);
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", files.identity_certificate);
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", files.private_key);
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", files.permissions_ca);
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", files.governance);
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", files.permissions);
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  // Check whatever security Fast DDS will load (ours or an XML profile's) before it does: it reports
  // most mistakes only as "initialization error".
  const auto get = [&](const std::string& name) {
    for (const auto& p : props)
      if (p.name() == name) return p.value();  // the first one, as Fast DDS's property lookup
    return std::string();
  };
  if (get("dds.sec.auth.plugin") != "builtin.PKI-DH" || get("dds.sec.access.plugin") != "builtin.Access-Permissions")
    return;
  security::Material m;
  m.identity_ca = get("dds.sec.auth.builtin.PKI-DH.identity_ca");
  m.identity_certificate = get("dds.sec.auth.builtin.PKI-DH.identity_certificate");
  m.private_key = get("dds.sec.auth.builtin.PKI-DH.private_key");
  m.permissions_ca = get("dds.sec.access.builtin.Access-Permissions.permissions_ca");
  m.governance = get("dds.sec.access.builtin.Access-Permissions.governance");
  m.permissions = get("dds.sec.access.builtin.Access-Permissions.permissions");
  security::check_or_throw(m, o.domain_id, context);
}

}  // namespace

Participant::Participant(const ParticipantOptions& options, const std::string& name) : name_(name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // A copy of PARTICIPANT_QOS_DEFAULT would ignore the XML profiles: load them, then ask the factory.
  factory->load_profiles();
  fdds::DomainParticipantQos qos;
  factory->get_default_participant_qos(qos);
  qos.name(name);
  const auto interfaces = interface_list(options);
  apply_transport(options, interfaces, qos);
  apply_discovery(options, qos);
  apply_security(options, name, qos);
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain_id), qos);
  if (!participant_) {
    throw std::runtime_error(
        "DDS: cannot create participant '" + name + "' in domain " + std::to_string(options.domain_id) +
        (security_dir(options).empty() ? std::string()
                                      : " (security on: check certificate validity, the permissions subject "
                                        "order 'CN=..., O=..., C=...' and file:// URIs; scripts/check-pki)"));
  }
  // One line for the component's start-up log: what this participant really uses.
  const auto& dc = qos.wire_protocol().builtin.discovery_config;
  const bool simple = dc.discoveryProtocol == eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE;
  std::string sec = "off";
  for (const auto& p : qos.properties().properties())
    if (p.name() == "dds.sec.auth.builtin.PKI-DH.identity_certificate")
      sec = "on (" + p.value() + "; Fast DDS auth race guard " + fastdds_auth_guard::describe() + ")";
  std::string ifs, transports = qos.transport().use_builtin_transports ? "SHM+UDPv4 (builtin)" : "";
  for (const auto& a : interfaces) ifs += (ifs.empty() ? "" : ",") + a;
  for (const auto& d : qos.transport().user_transports) {
    const char* kind = dynamic_cast<rtps::SharedMemTransportDescriptor*>(d.get()) ? "SHM"
                       : dynamic_cast<rtps::UDPv4TransportDescriptor*>(d.get()) ? "UDPv4"
                                                                                 : "other";
    transports += (transports.empty() ? "" : "+") + std::string(kind);
  }
  summary_ = "domain " + std::to_string(options.domain_id) + ", discovery " +
             (simple ? std::string("simple") : "client of " + std::to_string(dc.m_DiscoveryServers.size()) + " server(s)") +
             ", transport " + options.transport + ": " + transports + (ifs.empty() ? "" : " (UDP on " + ifs + ")") +
             ", security " + sec;
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw std::runtime_error("DDS: cannot create publisher/subscriber for " + name);
}

Participant::~Participant() {
  if (participant_) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

namespace {
eprosima::fastrtps::Duration_t duration(double s) {
  const auto sec = static_cast<std::int32_t>(s);
  return {sec, static_cast<std::uint32_t>((s - sec) * 1e9)};
}

template <class QosT>
void common_qos(const Qos& q, QosT& out) {
  out.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  out.durability().kind = q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  out.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  out.history().depth = q.depth;
  if (q.deadline_s > 0) out.deadline().period = duration(q.deadline_s);
  if (q.liveliness_lease_s > 0) {
    out.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    out.liveliness().lease_duration = duration(q.liveliness_lease_s);
  }
  if (q.exclusive_ownership) out.ownership().kind = fdds::EXCLUSIVE_OWNERSHIP_QOS;
}
}  // namespace

fdds::DataWriterQos writer_qos(const Qos& q) {
  fdds::DataWriterQos out = fdds::DATAWRITER_QOS_DEFAULT;
  common_qos(q, out);
  if (q.liveliness_lease_s > 0) out.liveliness().announcement_period = duration(q.liveliness_lease_s / 3.0);
  if (q.exclusive_ownership) out.ownership_strength().value = static_cast<std::uint32_t>(q.ownership_strength);
  // Samples of a control loop are small; synchronous publishing avoids a thread hop (lower latency).
  out.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  return out;
}

fdds::DataReaderQos reader_qos(const Qos& q) {
  fdds::DataReaderQos out = fdds::DATAREADER_QOS_DEFAULT;
  common_qos(q, out);
  return out;
}

SampleMeta sample_meta(const fdds::SampleInfo& info) {
  SampleMeta meta;
  meta.source_stamp_ns = static_cast<std::int64_t>(info.source_timestamp.seconds()) * 1000000000LL +
                         static_cast<std::int64_t>(info.source_timestamp.nanosec());
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the writer's 16-byte GUID
  for (std::size_t i = 0; i < 16; ++i) h = (h ^ info.publication_handle.value[i]) * 1099511628211ULL;
  meta.writer_id = h;
  meta.writer_sequence = static_cast<std::uint64_t>(info.sample_identity.sequence_number().to64long());
  return meta;
}

// ---- raw (undecoded) samples ------------------------------------------------------------------

void SerializedSample::assign(const std::uint8_t* data, std::size_t size) {
  payload_.reserve(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload_.data, data, size);
  payload_.length = static_cast<std::uint32_t>(size);
  // The CDR encapsulation kind is the first two bytes, big-endian (0x0001 = CDR little-endian).
  payload_.encapsulation = size >= 2 && data[1] == 0x01 ? CDR_LE : CDR_BE;
}

RawType::RawType(const RawTypeInfo& info) {
  setName(info.name.c_str());
  m_typeSize = info.max_size;
  m_isGetKeyDefined = false;  // edgefly's messages are keyless
}

bool RawType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  const auto& kept = static_cast<SerializedSample*>(data)->payload_;
  return payload->copy(&kept, true);  // the writer's payload holds m_typeSize; bigger is refused, as a typed writer does
}

bool RawType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  // Keep the bytes (encapsulation header included). Grows the kept buffer for a larger sample once.
  return static_cast<SerializedSample*>(data)->payload_.copy(payload, false);
}

std::function<std::uint32_t()> RawType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<SerializedSample*>(data)->payload_.length; };
}

void* RawType::createData() { return new SerializedSample(); }
void RawType::deleteData(void* data) { delete static_cast<SerializedSample*>(data); }
bool RawType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) { return false; }

void Participant::check_decoded(const std::string& type_name) const {
  if (dynamic_cast<RawType*>(participant_->find_type(type_name).get()) != nullptr)
    throw std::logic_error("DDS: participant '" + name_ + "' reads " + type_name +
                           " raw (RawReader); it cannot also read or write it decoded");
}

fdds::Topic* Participant::raw_topic(const std::string& name, const RawTypeInfo& type) {
  std::lock_guard<std::mutex> lock(mutex_);
  fdds::TypeSupport existing = participant_->find_type(type.name);
  if (!existing.empty() && dynamic_cast<RawType*>(existing.get()) == nullptr)
    throw std::logic_error("DDS: participant '" + name_ + "' reads or writes " + type.name +
                           " decoded; it cannot also read it raw (RawReader)");
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type.name)
      throw std::logic_error("DDS: topic " + name + " is of type " + it->second->get_type_name() + ", not " + type.name);
    return it->second;
  }
  if (existing.empty()) {
    fdds::TypeSupport raw(new RawType(type));
    if (raw.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS: cannot register raw type " + type.name);
  }
  auto* t = participant_->create_topic(name, type.name, fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("DDS: cannot create topic " + name + " of type " + type.name);
  topics_[name] = t;
  return t;
}

RawReader::RawReader(Participant& participant, const std::string& topic, const RawTypeInfo& type, const Qos& qos,
                     Callback on_data, ReaderEvents events)
    : topic_(topic), type_(type), on_data_(std::move(on_data)), events_(std::move(events)), participant_(&participant) {
  reader_ = participant.subscriber()->create_datareader(participant.raw_topic(topic, type), reader_qos(qos), this);
  if (!reader_)
    throw std::runtime_error("DDS: cannot create a reader on " + topic +
                             " (with security on: do the permissions of this role allow subscribing to it?)");
}

RawReader::~RawReader() {
  if (reader_) {
    reader_->set_listener(nullptr);
    participant_->subscriber()->delete_datareader(reader_);
  }
}

void RawReader::on_data_available(fdds::DataReader* reader) {
  fdds::SampleInfo info;
  while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    const SampleMeta meta = sample_meta(info);
    received_.fetch_add(1);
    if (on_data_) on_data_(sample_, meta);
  }
}

void RawReader::on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) {
  match_.update(s.current_count);
  if (events_.on_matched) events_.on_matched(s.current_count, s.current_count - s.current_count_change);
}

void RawReader::on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus&) {
  if (events_.on_deadline_missed) events_.on_deadline_missed();
}

void MatchTracker::update(int current_count) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    matched_.store(current_count);
  }
  cv_.notify_all();
}

bool MatchTracker::wait_for(int n, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return matched_.load() >= n; });
}

}  // namespace edgefly::dds
