// A guard against a race in Fast DDS 2.9.1's DDS Security (the version Debian 12 ships).
//
// SecurityManager::match_builtin_endpoints and ::match_builtin_key_exchange_endpoints fill one
// shared scratch ReaderProxyData / WriterProxyData member each and hand it to matched_*_add, with no
// lock. When a participant authenticates with several remote participants at once, two receive
// threads run them together and one remote participant's builtin secure endpoints get matched with
// another's data. The pair of participants then never exchanges its endpoints' crypto tokens, and
// every reader/writer pair between the two stays unmatched for the life of the processes, while all
// other pairs work (upstream fix: eProsima/Fast-DDS#3362, "Replaced SecurityManager temporary
// ProxyDatas with ProxyPools", released after 2.9.1). Clean-clone CI runs saw it three times: a
// relay that never heard its MPC, a recorder that never heard the reference generator, a rogue of
// the security tests that never heard the vehicle.
//
// A second race on the same library: SecurityManager::register_local_reader / _writer append the
// endpoint's crypto handle to its participant's handle list while receive threads look endpoints up
// in that list, unlocked, in ::decode_rtps_submessage (docs/security.md, "A second race"). The
// guard takes a shared_mutex exclusively around the registrations and shared around the decoding.
//
// A deadlock in the same library: SecurityManager::remove_participant destroys a leaving remote
// participant's handshake timer while holding the manager's mutex, and the timer's destruction can
// wait for a thread that waits for that mutex (docs/security.md, "A deadlock on leaving"). The guard
// destroys it after ::remove_participant has returned.
//
// The guard puts one mutex around each of the two matching functions. Both are exported by libfastrtps and
// called through its PLT, so a definition in the executable (which the dynamic linker searches
// first) takes their place; it locks and calls the library's own (dlvsym RTLD_NEXT). The
// executables export the seven symbols (edgefly_common's link options). EDGEFLY_FASTDDS_AUTH_GUARD=off
// calls the library's functions unlocked (to measure what the guard prevents:
// test/system/security/discovery_stress_main.cpp).
#pragma once

#include <cstdint>
#include <string>

namespace edgefly::fastdds_auth_guard {

/// True when the running process resolves Fast DDS's seven functions to the guard's and the guard is
/// not switched off.
bool active();
/// One line for a start-up log: "on (...)", "off (EDGEFLY_FASTDDS_AUTH_GUARD=off)" or "not in use (...)"
/// with the reason.
std::string describe();
/// How many times Fast DDS called the matching and registering functions through the guard (locked
/// or, when off, not; the per-message decoding is not counted):
/// > 0 once a secure participant has discovered a remote one, the proof that the guard is on the
/// library's call path.
std::uint64_t calls();
/// How many leaving participants' authentication infos the guard destroyed after
/// SecurityManager::remove_participant released its lock: > 0 once a secure participant has seen a
/// remote one leave, the proof that the deadlock's path goes through the guard.
std::uint64_t deferred_destructions();

}  // namespace edgefly::fastdds_auth_guard
