// See edgefly/common/fastdds_auth_guard.hpp: why, and what is locked.
#include "edgefly/common/fastdds_auth_guard.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <shared_mutex>
#include <vector>

#include <fastdds/rtps/resources/TimedEvent.h>
#include <fastrtps/config.h>

// The Itanium C++ ABI names of the two member functions (libfastrtps.so.2.9, version CODEABI_1.0).
// A non-static member function takes `this` as its first argument, so a free function with the
// same symbol name and (void*, const void*) parameters has its calling convention.
#define EDGEFLY_SM_MATCH_BUILTIN \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE"
#define EDGEFLY_SM_MATCH_KEY_EXCHANGE \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_20ParticipantProxyDataE"
// The second race: a local reader's or writer's crypto handle is appended to its participant's
// handle list (AES-GCM-GMAC key factory, reached from register_local_reader / _writer) while receive
// threads look endpoints up in that list, unlocked, to decode protected submessages
// (decode_rtps_submessage -> preprocess_secure_submsg -> lookup_reader / lookup_writer). A
// reallocation under a lookup reads freed memory.
#define EDGEFLY_SM_REGISTER_READER \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager21register_local_readerERKNS1_6GUID_tERKNS1_14PropertyPolicyERNS2_26EndpointSecurityAttributesE"
#define EDGEFLY_SM_REGISTER_WRITER \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager21register_local_writerERKNS1_6GUID_tERKNS1_14PropertyPolicyERNS2_26EndpointSecurityAttributesE"
#define EDGEFLY_SM_DECODE_SUBMESSAGE \
  "_ZNK8eprosima8fastrtps4rtps8security15SecurityManager22decode_rtps_submessageERNS1_12CDRMessage_tES5_RKNS1_12GuidPrefix_tE"

// A deadlock (docs/security.md, "A deadlock on leaving"): SecurityManager::remove_participant, run
// by a receive thread when a remote participant leaves, destroys that participant's authentication
// info while holding the manager's mutex shared. The info owns a TimedEvent (the handshake resend
// timer), and ~TimedEvent waits until the participant's event thread has finished its current timer.
// When that timer is a builtin reader's heartbeat response, it waits for the reader's mutex, held by
// a second receive thread that is delivering a crypto token to
// ::process_participant_volatile_message_secure, which waits for the manager's mutex exclusively.
// The guard takes the info out of the temporary that ::remove_discovered_participant_info gets
// (after that function has returned its handles) and destroys it once ::remove_participant has
// returned, with the manager's mutex released.
#define EDGEFLY_SM_REMOVE_PARTICIPANT \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager18remove_participantERKNS1_20ParticipantProxyDataE"
#define EDGEFLY_SM_REMOVE_AUTH_INFO                                                                     \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager34remove_discovered_participant_infoERKSt10unique_" \
  "ptrINS3_25DiscoveredParticipantInfo18AuthenticationInfoESt14default_deleteIS6_EE"

namespace {

constexpr const char* kLibraryVersion = "CODEABI_1.0";
using MatchFn = void (*)(void* self, const void* participant_data);

bool switched_off() {
  const char* v = std::getenv("EDGEFLY_FASTDDS_AUTH_GUARD");
  return v != nullptr && std::strcmp(v, "off") == 0;
}

// EDGEFLY_FASTDDS_AUTH_GUARD=no-deferral keeps the locks but lets ::remove_participant destroy the
// authentication info under its lock, as the library does: to measure the deadlock alone.
bool deferral_off() {
  const char* v = std::getenv("EDGEFLY_FASTDDS_AUTH_GUARD");
  return v != nullptr && (std::strcmp(v, "off") == 0 || std::strcmp(v, "no-deferral") == 0);
}

// The library's own function, found once. It cannot be missing: only the library calls the guard.
void* original(const char* symbol) {
  void* f = dlvsym(RTLD_NEXT, symbol, kLibraryVersion);
  if (f == nullptr) f = dlsym(RTLD_NEXT, symbol);
  if (f == nullptr) {
    std::fprintf(stderr, "edgefly fastdds_auth_guard: %s not found after the executable (%s)\n", symbol, dlerror());
    std::abort();
  }
  return f;
}

std::atomic<std::uint64_t> g_calls{0};

void guarded(std::mutex& mutex, MatchFn fn, void* self, const void* data) {
  g_calls.fetch_add(1, std::memory_order_relaxed);
  if (switched_off()) {
    fn(self, data);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex);
  fn(self, data);
}

std::mutex g_stateless_mutex;  // the scratch proxies of the stateless (handshake) endpoints
std::mutex g_volatile_mutex;   // the scratch proxies of the volatile secure (crypto token) endpoints
// The participants' local endpoint handle lists: registering takes it alone, decoding shared (the
// receive threads still decode in parallel with each other).
std::shared_mutex g_local_endpoints_mutex;

using RegisterFn = bool (*)(void* self, const void* guid, const void* properties, void* attributes);
using DecodeFn = int (*)(const void* self, void* message, void* out_message, const void* sender);

bool register_guarded(RegisterFn fn, void* self, const void* guid, const void* properties, void* attributes) {
  g_calls.fetch_add(1, std::memory_order_relaxed);
  if (switched_off()) return fn(self, guid, properties, attributes);
  std::unique_lock<std::shared_mutex> lock(g_local_endpoints_mutex);
  return fn(self, guid, properties, attributes);
}

// SecurityManager::DiscoveredParticipantInfo::AuthenticationInfo of Fast DDS 2.9.1 (a private
// header, src/cpp/rtps/security/SecurityManager.h): two handle pointers, a 4-byte status, an int64
// and a SequenceNumber_t (40 bytes, all trivially destructible), then std::unique_ptr<TimedEvent>
// event_, 48 bytes in all. The
// library's own remove_participant destroys it the same way: the TimedEvent at byte 40 through its
// virtual destructor, then operator delete(info, 48).
// Headers of another version (checked at build time: the library loaded must be the one built
// against, Debian 12's libfastrtps.so.2.9 is 2.9.1) pass ::remove_participant through untouched.
constexpr bool kAuthInfoLayoutKnown = FASTRTPS_VERSION_MAJOR == 2 && FASTRTPS_VERSION_MINOR == 9 && FASTRTPS_VERSION_MICRO == 1;
constexpr std::size_t kAuthInfoEventOffset = 40;
constexpr std::size_t kAuthInfoSize = 48;

void destroy_authentication_info(void* info) {
  auto* event = *reinterpret_cast<eprosima::fastrtps::rtps::TimedEvent**>(static_cast<char*>(info) + kAuthInfoEventOffset);
  delete event;
  ::operator delete(info, kAuthInfoSize);
}

// While this thread runs ::remove_participant: the authentication infos it removed, destroyed after.
thread_local std::vector<void*>* t_removed_auth_infos = nullptr;
std::atomic<std::uint64_t> g_deferred{0};

using RemoveParticipantFn = void (*)(void* self, const void* participant_data);
using RemoveAuthInfoFn = void (*)(void* self, const void* auth_unique_ptr);

}  // namespace

// The definitions that take the library's place (exported: see components/common/CMakeLists.txt).
extern "C" void edgefly_guard_match_builtin_endpoints(void* self, const void* data) __asm__(EDGEFLY_SM_MATCH_BUILTIN);
extern "C" void edgefly_guard_match_key_exchange_endpoints(void* self, const void* data) __asm__(EDGEFLY_SM_MATCH_KEY_EXCHANGE);

extern "C" bool edgefly_guard_register_local_reader(void* self, const void* guid, const void* properties, void* attributes)
    __asm__(EDGEFLY_SM_REGISTER_READER);
extern "C" bool edgefly_guard_register_local_writer(void* self, const void* guid, const void* properties, void* attributes)
    __asm__(EDGEFLY_SM_REGISTER_WRITER);
extern "C" int edgefly_guard_decode_rtps_submessage(const void* self, void* message, void* out_message, const void* sender)
    __asm__(EDGEFLY_SM_DECODE_SUBMESSAGE);
extern "C" void edgefly_guard_remove_participant(void* self, const void* participant_data)
    __asm__(EDGEFLY_SM_REMOVE_PARTICIPANT);
extern "C" void edgefly_guard_remove_discovered_participant_info(void* self, const void* auth_unique_ptr)
    __asm__(EDGEFLY_SM_REMOVE_AUTH_INFO);

extern "C" void edgefly_guard_match_builtin_endpoints(void* self, const void* data) {
  static const auto fn = reinterpret_cast<MatchFn>(original(EDGEFLY_SM_MATCH_BUILTIN));
  guarded(g_stateless_mutex, fn, self, data);
}

extern "C" void edgefly_guard_match_key_exchange_endpoints(void* self, const void* data) {
  static const auto fn = reinterpret_cast<MatchFn>(original(EDGEFLY_SM_MATCH_KEY_EXCHANGE));
  guarded(g_volatile_mutex, fn, self, data);
}

extern "C" bool edgefly_guard_register_local_reader(void* self, const void* guid, const void* properties, void* attributes) {
  static const auto fn = reinterpret_cast<RegisterFn>(original(EDGEFLY_SM_REGISTER_READER));
  return register_guarded(fn, self, guid, properties, attributes);
}

extern "C" bool edgefly_guard_register_local_writer(void* self, const void* guid, const void* properties, void* attributes) {
  static const auto fn = reinterpret_cast<RegisterFn>(original(EDGEFLY_SM_REGISTER_WRITER));
  return register_guarded(fn, self, guid, properties, attributes);
}

// Called for every protected submessage: not counted (the registrations show the guard is on the
// path), and the switch is read once (getenv scans the environment).
extern "C" int edgefly_guard_decode_rtps_submessage(const void* self, void* message, void* out_message, const void* sender) {
  static const auto fn = reinterpret_cast<DecodeFn>(original(EDGEFLY_SM_DECODE_SUBMESSAGE));
  static const bool off = switched_off();
  if (off) return fn(self, message, out_message, sender);
  std::shared_lock<std::shared_mutex> lock(g_local_endpoints_mutex);
  return fn(self, message, out_message, sender);
}

extern "C" void edgefly_guard_remove_participant(void* self, const void* participant_data) {
  static const auto fn = reinterpret_cast<RemoveParticipantFn>(original(EDGEFLY_SM_REMOVE_PARTICIPANT));
  static const bool off = deferral_off();  // not counted in calls(): deferred_destructions() shows this path
  if (off || !kAuthInfoLayoutKnown) return fn(self, participant_data);
  std::vector<void*> removed;
  {
    struct Scope {
      explicit Scope(std::vector<void*>* list) : previous(t_removed_auth_infos) { t_removed_auth_infos = list; }
      ~Scope() { t_removed_auth_infos = previous; }
      std::vector<void*>* previous;
    } scope(&removed);
    fn(self, participant_data);
  }
  for (void* info : removed) destroy_authentication_info(info);
  g_deferred.fetch_add(removed.size(), std::memory_order_relaxed);
}

// The argument is a const reference to the caller's temporary std::unique_ptr (one pointer). Inside
// ::remove_participant the guard empties it, so the caller's destructor of it finds nothing to delete.
extern "C" void edgefly_guard_remove_discovered_participant_info(void* self, const void* auth_unique_ptr) {
  static const auto fn = reinterpret_cast<RemoveAuthInfoFn>(original(EDGEFLY_SM_REMOVE_AUTH_INFO));
  fn(self, auth_unique_ptr);
  if (t_removed_auth_infos == nullptr) return;
  void** slot = const_cast<void**>(static_cast<void* const*>(auth_unique_ptr));
  if (*slot == nullptr) return;
  t_removed_auth_infos->push_back(*slot);
  *slot = nullptr;
}

namespace edgefly::fastdds_auth_guard {

namespace {
// Does the process's global lookup (the one libfastrtps's PLT uses) find the guard's definitions?
bool resolved_to_guard() {
  return dlsym(RTLD_DEFAULT, EDGEFLY_SM_MATCH_BUILTIN) == reinterpret_cast<void*>(&edgefly_guard_match_builtin_endpoints) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_MATCH_KEY_EXCHANGE) == reinterpret_cast<void*>(&edgefly_guard_match_key_exchange_endpoints) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_REGISTER_READER) == reinterpret_cast<void*>(&edgefly_guard_register_local_reader) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_REGISTER_WRITER) == reinterpret_cast<void*>(&edgefly_guard_register_local_writer) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_DECODE_SUBMESSAGE) == reinterpret_cast<void*>(&edgefly_guard_decode_rtps_submessage) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_REMOVE_PARTICIPANT) == reinterpret_cast<void*>(&edgefly_guard_remove_participant) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_REMOVE_AUTH_INFO) ==
             reinterpret_cast<void*>(&edgefly_guard_remove_discovered_participant_info) &&
         dlvsym(RTLD_NEXT, EDGEFLY_SM_MATCH_KEY_EXCHANGE, kLibraryVersion) != nullptr &&
         dlvsym(RTLD_NEXT, EDGEFLY_SM_DECODE_SUBMESSAGE, kLibraryVersion) != nullptr &&
         dlvsym(RTLD_NEXT, EDGEFLY_SM_REMOVE_AUTH_INFO, kLibraryVersion) != nullptr;
}
}  // namespace

std::uint64_t calls() { return g_calls.load(std::memory_order_relaxed); }

std::uint64_t deferred_destructions() { return g_deferred.load(std::memory_order_relaxed); }

bool active() { return !switched_off() && resolved_to_guard(); }

std::string describe() {
  if (!resolved_to_guard())
    return "not in use (the executable does not export the guard's symbols, or this Fast DDS has no "
           "SecurityManager::match_builtin_*_endpoints of ABI " + std::string(kLibraryVersion) + ")";
  if (switched_off()) return "off (EDGEFLY_FASTDDS_AUTH_GUARD=off)";
  if (deferral_off())
    return "on without the deferral (EDGEFLY_FASTDDS_AUTH_GUARD=no-deferral: ::remove_participant destroys the "
           "authentication info under its lock)";
  return std::string("on (SecurityManager::match_builtin_endpoints and ::match_builtin_key_exchange_endpoints "
                     "serialized; ::register_local_reader / _writer exclusive of ::decode_rtps_submessage; ") +
         (kAuthInfoLayoutKnown ? "::remove_participant's authentication info destroyed after its lock)"
                               : "::remove_participant passed through: built against Fast DDS other than 2.9.1)");
}

}  // namespace edgefly::fastdds_auth_guard
