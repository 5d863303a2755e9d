// See edgefly/common/fastdds_auth_guard.hpp: why, and what is locked.
#include "edgefly/common/fastdds_auth_guard.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

// The Itanium C++ ABI names of the two member functions (libfastrtps.so.2.9, version CODEABI_1.0).
// A non-static member function takes `this` as its first argument, so a free function with the
// same symbol name and (void*, const void*) parameters has its calling convention.
#define EDGEFLY_SM_MATCH_BUILTIN \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE"
#define EDGEFLY_SM_MATCH_KEY_EXCHANGE \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_20ParticipantProxyDataE"

namespace {

constexpr const char* kLibraryVersion = "CODEABI_1.0";
using MatchFn = void (*)(void* self, const void* participant_data);

bool switched_off() {
  const char* v = std::getenv("EDGEFLY_FASTDDS_AUTH_GUARD");
  return v != nullptr && std::strcmp(v, "off") == 0;
}

// The library's own function, found once. It cannot be missing: only the library calls the guard.
MatchFn original(const char* symbol) {
  void* f = dlvsym(RTLD_NEXT, symbol, kLibraryVersion);
  if (f == nullptr) f = dlsym(RTLD_NEXT, symbol);
  if (f == nullptr) {
    std::fprintf(stderr, "edgefly fastdds_auth_guard: %s not found after the executable (%s)\n", symbol, dlerror());
    std::abort();
  }
  return reinterpret_cast<MatchFn>(f);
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

}  // namespace

// The two definitions that take the library's place (exported: see components/common/CMakeLists.txt).
extern "C" void edgefly_guard_match_builtin_endpoints(void* self, const void* data) __asm__(EDGEFLY_SM_MATCH_BUILTIN);
extern "C" void edgefly_guard_match_key_exchange_endpoints(void* self, const void* data) __asm__(EDGEFLY_SM_MATCH_KEY_EXCHANGE);

extern "C" void edgefly_guard_match_builtin_endpoints(void* self, const void* data) {
  static const MatchFn fn = original(EDGEFLY_SM_MATCH_BUILTIN);
  guarded(g_stateless_mutex, fn, self, data);
}

extern "C" void edgefly_guard_match_key_exchange_endpoints(void* self, const void* data) {
  static const MatchFn fn = original(EDGEFLY_SM_MATCH_KEY_EXCHANGE);
  guarded(g_volatile_mutex, fn, self, data);
}

namespace edgefly::fastdds_auth_guard {

namespace {
// Does the process's global lookup (the one libfastrtps's PLT uses) find the guard's definitions?
bool resolved_to_guard() {
  return dlsym(RTLD_DEFAULT, EDGEFLY_SM_MATCH_BUILTIN) == reinterpret_cast<void*>(&edgefly_guard_match_builtin_endpoints) &&
         dlsym(RTLD_DEFAULT, EDGEFLY_SM_MATCH_KEY_EXCHANGE) == reinterpret_cast<void*>(&edgefly_guard_match_key_exchange_endpoints) &&
         dlvsym(RTLD_NEXT, EDGEFLY_SM_MATCH_KEY_EXCHANGE, kLibraryVersion) != nullptr;
}
}  // namespace

std::uint64_t calls() { return g_calls.load(std::memory_order_relaxed); }

bool active() { return !switched_off() && resolved_to_guard(); }

std::string describe() {
  if (!resolved_to_guard())
    return "not in use (the executable does not export the guard's symbols, or this Fast DDS has no "
           "SecurityManager::match_builtin_*_endpoints of ABI " + std::string(kLibraryVersion) + ")";
  if (switched_off()) return "off (EDGEFLY_FASTDDS_AUTH_GUARD=off)";
  return "on (SecurityManager::match_builtin_endpoints and ::match_builtin_key_exchange_endpoints serialized)";
}

}  // namespace edgefly::fastdds_auth_guard
