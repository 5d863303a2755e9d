// See edgefly/common/fastdds_auth_guard.hpp: why, and what is locked.
#include "edgefly/common/fastdds_auth_guard.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <shared_mutex>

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

namespace {

constexpr const char* kLibraryVersion = "CODEABI_1.0";
using MatchFn = void (*)(void* self, const void* participant_data);

bool switched_off() {
  const char* v = std::getenv("EDGEFLY_FASTDDS_AUTH_GUARD");
  return v != nullptr && std::strcmp(v, "off") == 0;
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

}  // namespace

// The two definitions that take the library's place (exported: see components/common/CMakeLists.txt).
extern "C" void edgefly_guard_match_builtin_endpoints(void* self, const void* data) __asm__(EDGEFLY_SM_MATCH_BUILTIN);
extern "C" void edgefly_guard_match_key_exchange_endpoints(void* self, const void* data) __asm__(EDGEFLY_SM_MATCH_KEY_EXCHANGE);

extern "C" bool edgefly_guard_register_local_reader(void* self, const void* guid, const void* properties, void* attributes)
    __asm__(EDGEFLY_SM_REGISTER_READER);
extern "C" bool edgefly_guard_register_local_writer(void* self, const void* guid, const void* properties, void* attributes)
    __asm__(EDGEFLY_SM_REGISTER_WRITER);
extern "C" int edgefly_guard_decode_rtps_submessage(const void* self, void* message, void* out_message, const void* sender)
    __asm__(EDGEFLY_SM_DECODE_SUBMESSAGE);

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

namespace edgefly::fastdds_auth_guard {

namespace {
// Does the process's global lookup (the one libfastrtps's PLT uses) find the guard's definitions?
bool resolved_to_guard() {
  return dlsym(RTLD_DEFAULT, EDGEFLY_SM_MATCH_BUILTIN) == reinterpret_cast<void*>(&edgefly_guard_match_builtin_endpoints) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_MATCH_KEY_EXCHANGE) == reinterpret_cast<void*>(&edgefly_guard_match_key_exchange_endpoints) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_REGISTER_READER) == reinterpret_cast<void*>(&edgefly_guard_register_local_reader) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_REGISTER_WRITER) == reinterpret_cast<void*>(&edgefly_guard_register_local_writer) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_DECODE_SUBMESSAGE) == reinterpret_cast<void*>(&edgefly_guard_decode_rtps_submessage) &&
         dlvsym(RTLD_NEXT, EDGEFLY_SM_MATCH_KEY_EXCHANGE, kLibraryVersion) != nullptr &&
         dlvsym(RTLD_NEXT, EDGEFLY_SM_DECODE_SUBMESSAGE, kLibraryVersion) != nullptr;
}
}  // namespace

std::uint64_t calls() { return g_calls.load(std::memory_order_relaxed); }

bool active() { return !switched_off() && resolved_to_guard(); }

std::string describe() {
  if (!resolved_to_guard())
    return "not in use (the executable does not export the guard's symbols, or this Fast DDS has no "
           "SecurityManager::match_builtin_*_endpoints of ABI " + std::string(kLibraryVersion) + ")";
  if (switched_off()) return "off (EDGEFLY_FASTDDS_AUTH_GUARD=off)";
  return "on (SecurityManager::match_builtin_endpoints and ::match_builtin_key_exchange_endpoints serialized; "
         "::register_local_reader / _writer exclusive of ::decode_rtps_submessage)";
}

}  // namespace edgefly::fastdds_auth_guard
