// The only place edgefly touches the Fast DDS API: a participant factory and typed writer/reader
// helpers with the QoS a control loop needs. Components use these and never include Fast DDS
// headers themselves, so a move to Fast DDS 3.x stays inside this file and dds.cpp.
#pragma once

#include "edgefly/common/params.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <utility>
#include <map>
#include <memory>
#include <thread>
#include <mutex>
#include <stdexcept>
#include <string>

namespace edgefly::dds {

/// How a participant finds its peers and which transports it uses (config keys under "dds.").
struct ParticipantOptions {
  int domain_id = 0;                  // DDS domain; ROS_DOMAIN_ID is the usual source
  std::string transport = "default";  // default (XML profile or SHM+UDPv4), shm+udp, udp
  std::string discovery = "auto";     // auto (servers if given, else simple), simple, client, super_client
  std::string discovery_servers;      // "host:port;host:port" — position = server id; else ROS_DISCOVERY_SERVER
  std::string security_dir;           // folder with DDS Security material ("" = security off)
  std::string security_role;          // identity in security_dir (defaults to the component's role)
  std::string interfaces;             // IPv4 addresses UDP may use ("" = env EDGEFLY_DDS_INTERFACES, else all)
  double announcement_period_s = 0.5; // participant announcement period (0 = the XML profile's / Fast DDS's 3 s)

  void bind(params::Table& table);
};

/// Topic name for a vehicle namespace, ROS 2 style: topic("uav1", "odometry") == "rt/uav1/odometry".
std::string topic_name(const std::string& ns, const std::string& name);

/// A sample's serialized bytes exactly as they came off the wire: the 4-byte CDR encapsulation
/// header, then the CDR body (what rosbag2 stores in a bag and Foxglove decodes). The RawReader that
/// owns it reuses it for every sample, so it grows once to the largest sample and then no longer
/// allocates; the bytes are valid during the reader's callback only.
class SerializedSample {
 public:
  SerializedSample() = default;
  SerializedSample(const SerializedSample&) = delete;  // owns its buffer
  SerializedSample& operator=(const SerializedSample&) = delete;

  const std::uint8_t* data() const { return payload_.data; }
  std::size_t size() const { return payload_.length; }
  /// Replaces the bytes (e.g. a sample read back from a file, or a test's).
  void assign(const std::uint8_t* data, std::size_t size);

 private:
  friend class RawType;
  template <class Msg, class PubSubType>
  friend class Decoder;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_;
};

/// What a raw reader needs of a generated type: its registered DDS name and its maximum serialized
/// size (the reader's payload pool starts at that size, as it does for the typed reader).
struct RawTypeInfo {
  std::string name;            // e.g. "nav_msgs::msg::dds_::Odometry_"
  std::uint32_t max_size = 0;  // the generated PubSubType's m_typeSize (encapsulation included)

  template <class PubSubType>
  static RawTypeInfo of() {
    PubSubType t;
    return {t.getName(), t.m_typeSize};
  }
};

/// A TopicDataType that keeps a sample's serialized payload instead of decoding it. It is registered
/// under the generated type's name, so it matches the typed writers of every other process (DDS
/// matches keyless types by name; no TypeObject is generated here). A participant reads a type
/// either raw or decoded, not both: the name is registered once per participant (checked).
class RawType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawType(const RawTypeInfo& info);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
};

class Participant {
 public:
  Participant(const ParticipantOptions& options, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }

  /// Registers PubSubType once and returns the topic (created once per name).
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = topics_.find(name); it != topics_.end()) {
      check_decoded(it->second->get_type_name());
      return it->second;
    }
    eprosima::fastdds::dds::TypeSupport type(new PubSubType());
    const std::string type_name = type.get_type_name();
    if (!participant_->find_type(type_name).empty()) check_decoded(type_name);
    if (!participant_->find_type(type_name).empty() || type.register_type(participant_) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      auto* t = participant_->create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
      if (!t) throw std::runtime_error("DDS: cannot create topic " + name + " of type " + type_name);
      topics_[name] = t;
      return t;
    }
    throw std::runtime_error("DDS: cannot register type " + type_name);
  }

  /// Registers `type` as a RawType once and returns the topic (created once per name). Throws if the
  /// participant already reads or writes that type decoded.
  eprosima::fastdds::dds::Topic* raw_topic(const std::string& name, const RawTypeInfo& type);

  const std::string& name() const { return name_; }
  /// "domain 0, discovery simple, transport default: SHM+UDPv4 (UDP on 127.0.0.1), security on (file://...)".
  const std::string& summary() const { return summary_; }

 private:
  std::string name_;
  std::string summary_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  /// Throws if `type_name` is registered as a RawType (a typed reader cannot take from it).
  void check_decoded(const std::string& type_name) const;

  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::mutex mutex_;
};

/// The QoS a control loop needs. Defaults: best-effort, keep-last-1, volatile — newest sample wins.
struct Qos {
  bool reliable = false;
  int depth = 1;                      // keep-last depth
  bool transient_local = false;       // late joiners get the last sample (status topics)
  double deadline_s = 0.0;            // 0 = none; reader/writer deadline period
  double liveliness_lease_s = 0.0;    // 0 = automatic (default); > 0 = MANUAL_BY_TOPIC with this lease
  bool exclusive_ownership = false;   // EXCLUSIVE ownership (hot standby)
  int ownership_strength = 0;         // writer only

  static Qos state() { return {}; }
  /// MPC commands: best-effort, keep-last-1. Each command carries the whole plan and supersedes the
  /// last; the relay bridges a lost one with the plan it holds (a resend would come late and be
  /// refused as stale). A reliable writer cost the MPC ~1.3 points of a core in heartbeats,
  /// ACKNACKs and timer wake-ups (docs/results.md, "Command QoS").
  static Qos command() { return {}; }
  /// Hot standby's command topic: EXCLUSIVE ownership and a DEADLINE (request/offered: a relay
  /// requesting one matches only writers offering one as short), kept reliable, the QoS its failover
  /// times were measured with (docs/resilience.md). The writer adds its strength and liveliness lease.
  static Qos command_standby(double deadline_s) {
    Qos q;
    q.reliable = true;
    q.exclusive_ownership = true;
    q.deadline_s = deadline_s;
    return q;
  }
  static Qos status() { Qos q; q.reliable = true; q.transient_local = true; return q; }
  static Qos stream(int depth) { Qos q; q.reliable = true; q.depth = depth; return q; }
  /// The MPC's read of the relay's loop timing: best-effort (a lost sample only thins the delay
  /// estimate's window), so the MPC process sends no ACKNACK per sample.
  static Qos timing_feedback() { Qos q; q.depth = 10; return q; }
};

eprosima::fastdds::dds::DataWriterQos writer_qos(const Qos& q);
eprosima::fastdds::dds::DataReaderQos reader_qos(const Qos& q);

/// Called from the DDS listener thread when the number of matched peers changes (a replica joining,
/// or leaving at the end of its participant lease).
using MatchCallback = std::function<void(int matched, int was)>;

/// Counts matched peers and lets a caller wait for them (used by writers and readers alike).
class MatchTracker {
 public:
  void update(int current_count);
  int matched() const { return matched_.load(); }
  /// Waits until at least n peers are matched; false on timeout.
  bool wait_for(int n, std::chrono::milliseconds timeout) const;

 private:
  std::atomic<int> matched_{0};
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
};

template <class Msg, class PubSubType>
class Writer : private eprosima::fastdds::dds::DataWriterListener {
 public:
  Writer(Participant& participant, const std::string& topic, const Qos& qos = Qos::state(),
         MatchCallback on_matched = {})
      : topic_(topic), on_matched_(std::move(on_matched)) {
    writer_ = participant.publisher()->create_datawriter(participant.topic<PubSubType>(topic), writer_qos(qos), this);
    if (!writer_)
      throw std::runtime_error("DDS: cannot create a writer on " + topic +
                               " (with security on: do the permissions of this role allow publishing it?)");
    participant_ = &participant;
  }
  ~Writer() override {
    if (writer_) participant_->publisher()->delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  bool write(const Msg& msg) { return writer_->write(const_cast<Msg*>(&msg)); }
  /// MANUAL_BY_TOPIC liveliness: a write also asserts; call this when there is nothing to write.
  void assert_liveliness() { writer_->assert_liveliness(); }
  int matched() const { return match_.matched(); }
  bool wait_for_matched(int n, std::chrono::milliseconds timeout) const { return match_.wait_for(n, timeout); }
  const std::string& topic() const { return topic_; }

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
    match_.update(s.current_count);
    if (on_matched_) on_matched_(s.current_count, s.current_count - s.current_count_change);
  }

  std::string topic_;
  MatchCallback on_matched_;
  Participant* participant_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  MatchTracker match_;
};

/// Metadata of a received sample.
struct SampleMeta {
  std::int64_t source_stamp_ns = 0;   // the writer's source timestamp (its clock)
  std::uint64_t writer_id = 0;        // hash of the writer's GUID (tells replicas apart)
  std::int32_t ownership_strength = 0;
  std::uint64_t writer_sequence = 0;  // the writer's DDS sequence number of the sample (1, 2, ...)
};

/// The metadata of a taken sample (shared by Reader and RawReader).
SampleMeta sample_meta(const eprosima::fastdds::dds::SampleInfo& info);

/// Events other than data.
struct ReaderEvents {
  std::function<void()> on_deadline_missed;
  MatchCallback on_matched;
};

/// Calls on_data from the DDS listener thread for every valid sample taken.
template <class Msg, class PubSubType>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using Callback = std::function<void(const Msg&, const SampleMeta&)>;

  Reader(Participant& participant, const std::string& topic, const Qos& qos, Callback on_data,
         ReaderEvents events = {})
      : topic_(topic), on_data_(std::move(on_data)), events_(std::move(events)), participant_(&participant) {
    reader_ = participant.subscriber()->create_datareader(participant.topic<PubSubType>(topic), reader_qos(qos), this);
    if (!reader_)
      throw std::runtime_error("DDS: cannot create a reader on " + topic +
                               " (with security on: do the permissions of this role allow subscribing to it?)");
  }
  ~Reader() override {
    if (reader_) {
      reader_->set_listener(nullptr);
      participant_->subscriber()->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  int matched() const { return match_.matched(); }
  bool wait_for_matched(int n, std::chrono::milliseconds timeout) const { return match_.wait_for(n, timeout); }
  std::uint64_t received() const { return received_.load(); }
  const std::string& topic() const { return topic_; }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&msg_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const SampleMeta meta = sample_meta(info);
      received_.fetch_add(1);
      if (on_data_) on_data_(msg_, meta);
    }
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
    match_.update(s.current_count);
    if (events_.on_matched) events_.on_matched(s.current_count, s.current_count - s.current_count_change);
  }
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override {
    if (events_.on_deadline_missed) events_.on_deadline_missed();
  }

  std::string topic_;
  Callback on_data_;
  ReaderEvents events_;
  Participant* participant_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  Msg msg_;  // reused: the listener thread takes into it, so no allocation per sample for fixed types
  MatchTracker match_;
  std::atomic<std::uint64_t> received_{0};
};

/// Calls on_data from the DDS listener thread with every valid sample's serialized bytes, undecoded
/// (no re-encoding: what a recording stores and a bridge forwards is what the writer sent). QoS,
/// metadata and events as the typed Reader. Decode the bytes with a Decoder when values are needed.
class RawReader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using Callback = std::function<void(SerializedSample&, const SampleMeta&)>;

  RawReader(Participant& participant, const std::string& topic, const RawTypeInfo& type, const Qos& qos,
            Callback on_data, ReaderEvents events = {});
  ~RawReader() override;
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  int matched() const { return match_.matched(); }
  bool wait_for_matched(int n, std::chrono::milliseconds timeout) const { return match_.wait_for(n, timeout); }
  std::uint64_t received() const { return received_.load(); }
  const std::string& topic() const { return topic_; }
  const RawTypeInfo& type() const { return type_; }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override;

  std::string topic_;
  RawTypeInfo type_;
  Callback on_data_;
  ReaderEvents events_;
  Participant* participant_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  SerializedSample sample_;  // reused for every sample (see SerializedSample)
  MatchTracker match_;
  std::atomic<std::uint64_t> received_{0};
};

/// Decodes serialized bytes with the generated PubSubType: the same code a typed Reader runs on the
/// same bytes. One per stream; the decoded message is reused (no allocation per sample for types
/// whose strings and sequences keep their size).
template <class Msg, class PubSubType>
class Decoder {
 public:
  /// `expected`: the raw reader's type; a decoder of another type is a programming error (throws).
  explicit Decoder(const RawTypeInfo& expected) {
    if (expected.name != type_.getName())
      throw std::logic_error("dds::Decoder: decodes " + std::string(type_.getName()) + ", but the stream is of type " +
                             expected.name);
  }
  /// The decoded message (valid until the next call), or nullptr if the bytes are not a valid Msg.
  const Msg* decode(SerializedSample& s) { return type_.deserialize(&s.payload_, &msg_) ? &msg_ : nullptr; }
  /// The bytes a typed Writer sends for `m` (tests, and the inverse of decode).
  bool encode(const Msg& m, SerializedSample& out) {
    out.payload_.reserve(type_.getSerializedSizeProvider(const_cast<Msg*>(&m))());
    return type_.serialize(const_cast<Msg*>(&m), &out.payload_);
  }

 private:
  PubSubType type_;
  Msg msg_;
};


/// Writes a Writer's samples from a thread of its own, so that the caller never waits inside
/// DataWriter::write. A control loop needs it for writers whose readers can restart: Fast DDS 2.9.1
/// opens a shared-memory port on the first send to it and runs the port's health check there,
/// which can sleep a third of healthy_check_timeout_ms (333 ms) before it returns
/// (docs/resilience.md, "Not done, and known limits"). Asynchronous publishing would move the send
/// to Fast DDS's flow-controller thread instead, which 2.9.1 can deadlock (docs/security.md).
/// post() queues a copy (at most `capacity`; when full, the oldest is dropped and counted);
/// destruction writes what is queued, then joins.
template <class Msg, class PubSubType>
class OffThreadWriter {
 public:
  OffThreadWriter(Writer<Msg, PubSubType>& writer, std::size_t capacity)
      : writer_(writer), capacity_(std::max<std::size_t>(1, capacity)), thread_([this] { run(); }) {}
  ~OffThreadWriter() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_one();
    thread_.join();
  }
  OffThreadWriter(const OffThreadWriter&) = delete;
  OffThreadWriter& operator=(const OffThreadWriter&) = delete;

  void post(const Msg& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (queue_.size() >= capacity_) {
        queue_.pop_front();
        dropped_.fetch_add(1, std::memory_order_relaxed);
      }
      queue_.push_back(msg);
    }
    cv_.notify_one();
  }
  /// Samples dropped because the writing thread had fallen `capacity` behind.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stop_ and nothing left to write
      Msg msg = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      writer_.write(msg);
      lock.lock();
    }
  }

  Writer<Msg, PubSubType>& writer_;
  const std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Msg> queue_;
  bool stop_ = false;
  std::atomic<std::uint64_t> dropped_{0};
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace edgefly::dds
