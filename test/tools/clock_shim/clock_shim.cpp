// libedgefly-clock-shim.so: an LD_PRELOAD that gives the unmodified executables a second host's wall
// clock (issue 16: two hosts, two clocks). Only CLOCK_REALTIME and what derives from it move:
//
//   shifted(real) = real + offset + drift_ppm * 1e-6 * (real - anchor)
//
// from a common anchor shared by every process of the simulated host, so they all read the same
// shifted clock. Monotonic clocks are not touched: two hosts' monotonic clocks are unrelated anyway,
// and Fast DDS's timed events and the vehicle's pacing run on them (Debian's libfaketime breaks both:
// issue 16). Environment:
//   EDGEFLY_CLOCK_OFFSET_S   the offset at the anchor [s] (default 0)
//   EDGEFLY_CLOCK_DRIFT_PPM  the rate error [ppm] (default 0)
//   EDGEFLY_CLOCK_ANCHOR_NS  the anchor, real CLOCK_REALTIME [ns]; required when the drift is not 0
//   EDGEFLY_CLOCK_BOOT_ID    optional: the text /proc/sys/kernel/random/boot_id reads as (a second
//                            host's identity; edgefly's host_id() compares boot ids)
// A bad value prints one line naming the variable and exits 2 (before main).
//
// Intercepted (found with nm -D on the robot-side executables, libfastrtps 2.9, libstdc++, spdlog):
//   reads:   clock_gettime, gettimeofday, time (CLOCK_REALTIME, _COARSE, _ALARM, CLOCK_TAI)
//   waits on an absolute realtime deadline, converted back to the real clock before the kernel sees
//   them: clock_nanosleep(REALTIME, TIMER_ABSTIME), pthread_cond_timedwait (a realtime condvar),
//   pthread_cond_clockwait, pthread_mutex_timedlock, pthread_mutex_clocklock, sem_timedwait,
//   sem_clockwait, timerfd_settime (a CLOCK_REALTIME timerfd with TFD_TIMER_ABSTIME)
//   boot id: open, open64, openat, openat64, fopen, fopen64 of /proc/sys/kernel/random/boot_id
// Not intercepted: the vDSO called directly (nothing here does), raw syscalls, timer_create.
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <semaphore.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/time.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <atomic>

namespace {

constexpr int64_t kNsPerS = 1000000000LL;
constexpr char kBootIdPath[] = "/proc/sys/kernel/random/boot_id";

int64_t g_offset_ns = 0;
long double g_drift = 0.0L;  // fraction, not ppm
int64_t g_anchor_ns = 0;
bool g_active = false;
const char* g_boot_id = nullptr;

using clock_gettime_fn = int (*)(clockid_t, struct timespec*);
clock_gettime_fn real_clock_gettime_fn = nullptr;

template <typename F>
F next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

[[noreturn]] void die(const char* var, const char* value, const char* want) {
  fprintf(stderr, "edgefly-clock-shim: %s='%s': %s\n", var, value ? value : "", want);
  _exit(2);
}

long double parse_double(const char* var, long double lo, long double hi) {
  const char* v = getenv(var);
  if (v == nullptr || *v == '\0') return 0.0L;
  char* end = nullptr;
  errno = 0;
  const long double d = strtold(v, &end);
  if (errno != 0 || end == v || *end != '\0' || !(d >= lo && d <= hi)) die(var, v, "want a number in range");
  return d;
}

int64_t real_realtime_ns() {
  struct timespec ts {};
  real_clock_gettime_fn(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

__attribute__((constructor)) void init() {
  real_clock_gettime_fn = next<clock_gettime_fn>("clock_gettime");
  const long double offset_s = parse_double("EDGEFLY_CLOCK_OFFSET_S", -1e9L, 1e9L);
  const long double ppm = parse_double("EDGEFLY_CLOCK_DRIFT_PPM", -1e5L, 1e5L);
  g_offset_ns = static_cast<int64_t>(offset_s * 1e9L + (offset_s >= 0 ? 0.5L : -0.5L));
  g_drift = ppm * 1e-6L;
  const char* a = getenv("EDGEFLY_CLOCK_ANCHOR_NS");
  if (a != nullptr && *a != '\0') {
    char* end = nullptr;
    errno = 0;
    const long long v = strtoll(a, &end, 10);
    if (errno != 0 || end == a || *end != '\0' || v < 0)
      die("EDGEFLY_CLOCK_ANCHOR_NS", a, "want CLOCK_REALTIME in integer nanoseconds (date +%s%N)");
    g_anchor_ns = v;
  } else if (g_drift != 0.0L) {
    die("EDGEFLY_CLOCK_ANCHOR_NS", "", "required with a drift: one anchor for every process of the shifted host");
  } else {
    g_anchor_ns = real_realtime_ns();
  }
  g_active = g_offset_ns != 0 || g_drift != 0.0L;
  const char* b = getenv("EDGEFLY_CLOCK_BOOT_ID");
  if (b != nullptr && *b != '\0') g_boot_id = b;
}

int64_t round_ld(long double x) { return static_cast<int64_t>(x >= 0 ? x + 0.5L : x - 0.5L); }

int64_t to_shifted(int64_t real_ns) {
  return real_ns + g_offset_ns + round_ld(static_cast<long double>(real_ns - g_anchor_ns) * g_drift);
}
// The exact inverse (to the nanosecond): shifted - anchor - offset = (real - anchor) * (1 + drift).
int64_t to_real(int64_t shifted_ns) {
  return g_anchor_ns + round_ld(static_cast<long double>(shifted_ns - g_anchor_ns - g_offset_ns) / (1.0L + g_drift));
}

int64_t ts_ns(const struct timespec& ts) { return static_cast<int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec; }
struct timespec ns_ts(int64_t ns) {
  struct timespec ts {};
  ts.tv_sec = static_cast<time_t>(ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(ns % kNsPerS);
  if (ts.tv_nsec < 0) {
    ts.tv_nsec += kNsPerS;
    --ts.tv_sec;
  }
  return ts;
}

bool realtime_family(clockid_t c) {
  return c == CLOCK_REALTIME || c == CLOCK_REALTIME_COARSE || c == CLOCK_REALTIME_ALARM || c == CLOCK_TAI;
}

// An absolute deadline on the shifted realtime clock, as the kernel's real one. Null or an invalid
// timespec is passed through for the real call to reject.
const struct timespec* deadline_to_real(const struct timespec* abs, struct timespec& out) {
  if (!g_active || abs == nullptr || abs->tv_nsec < 0 || abs->tv_nsec >= kNsPerS) return abs;
  out = ns_ts(to_real(ts_ns(*abs)));
  return &out;
}

// glibc's condvar keeps its clock in __wrefs (nptl internaltypes.h: __PTHREAD_COND_CLOCK_MONOTONIC_MASK 2).
bool cond_is_realtime(pthread_cond_t* c) {
  const unsigned w = __atomic_load_n(&c->__data.__wrefs, __ATOMIC_RELAXED);
  return (w & 2u) == 0;
}

// timerfds created on the realtime clock (timerfd_settime with TFD_TIMER_ABSTIME needs converting).
constexpr int kMaxFd = 4096;
std::atomic<bool> g_realtime_timerfd[kMaxFd];

int boot_id_fd() {
  const int fd = memfd_create("edgefly-boot-id", MFD_CLOEXEC);
  if (fd < 0) return -1;
  const size_t n = strlen(g_boot_id);
  if (write(fd, g_boot_id, n) != static_cast<ssize_t>(n) || write(fd, "\n", 1) != 1 || lseek(fd, 0, SEEK_SET) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

bool is_boot_id(const char* path) { return g_boot_id != nullptr && path != nullptr && strcmp(path, kBootIdPath) == 0; }

}  // namespace

extern "C" {

int clock_gettime(clockid_t clk, struct timespec* tp) {
  if (real_clock_gettime_fn == nullptr) real_clock_gettime_fn = next<clock_gettime_fn>("clock_gettime");
  const int rc = real_clock_gettime_fn(clk, tp);
  if (rc == 0 && g_active && realtime_family(clk)) *tp = ns_ts(to_shifted(ts_ns(*tp)));
  return rc;
}

int gettimeofday(struct timeval* tv, void* tz) {
  static const auto real = next<int (*)(struct timeval*, void*)>("gettimeofday");
  const int rc = real(tv, tz);
  if (rc == 0 && g_active) {
    const int64_t ns = to_shifted(static_cast<int64_t>(tv->tv_sec) * kNsPerS + tv->tv_usec * 1000LL);
    const struct timespec ts = ns_ts(ns);
    tv->tv_sec = ts.tv_sec;
    tv->tv_usec = ts.tv_nsec / 1000;
  }
  return rc;
}

time_t time(time_t* out) {
  struct timespec ts {};
  clock_gettime(CLOCK_REALTIME, &ts);
  if (out != nullptr) *out = ts.tv_sec;
  return ts.tv_sec;
}

int clock_nanosleep(clockid_t clk, int flags, const struct timespec* req, struct timespec* rem) {
  static const auto real =
      next<int (*)(clockid_t, int, const struct timespec*, struct timespec*)>("clock_nanosleep");
  struct timespec conv {};
  if ((flags & TIMER_ABSTIME) != 0 && realtime_family(clk)) req = deadline_to_real(req, conv);
  return real(clk, flags, req, rem);
}

int pthread_cond_timedwait(pthread_cond_t* c, pthread_mutex_t* m, const struct timespec* abs) {
  static const auto real = reinterpret_cast<int (*)(pthread_cond_t*, pthread_mutex_t*, const struct timespec*)>(
      dlvsym(RTLD_NEXT, "pthread_cond_timedwait", "GLIBC_2.3.2"));
  struct timespec conv {};
  if (cond_is_realtime(c)) abs = deadline_to_real(abs, conv);
  return real(c, m, abs);
}

int pthread_cond_clockwait(pthread_cond_t* c, pthread_mutex_t* m, clockid_t clk, const struct timespec* abs) {
  static const auto real =
      next<int (*)(pthread_cond_t*, pthread_mutex_t*, clockid_t, const struct timespec*)>("pthread_cond_clockwait");
  struct timespec conv {};
  if (realtime_family(clk)) abs = deadline_to_real(abs, conv);
  return real(c, m, clk, abs);
}

int pthread_mutex_timedlock(pthread_mutex_t* m, const struct timespec* abs) {
  static const auto real = next<int (*)(pthread_mutex_t*, const struct timespec*)>("pthread_mutex_timedlock");
  struct timespec conv {};
  return real(m, deadline_to_real(abs, conv));
}

int pthread_mutex_clocklock(pthread_mutex_t* m, clockid_t clk, const struct timespec* abs) {
  static const auto real = next<int (*)(pthread_mutex_t*, clockid_t, const struct timespec*)>("pthread_mutex_clocklock");
  struct timespec conv {};
  if (realtime_family(clk)) abs = deadline_to_real(abs, conv);
  return real(m, clk, abs);
}

int sem_timedwait(sem_t* s, const struct timespec* abs) {
  static const auto real = next<int (*)(sem_t*, const struct timespec*)>("sem_timedwait");
  struct timespec conv {};
  return real(s, deadline_to_real(abs, conv));
}

int sem_clockwait(sem_t* s, clockid_t clk, const struct timespec* abs) {
  static const auto real = next<int (*)(sem_t*, clockid_t, const struct timespec*)>("sem_clockwait");
  struct timespec conv {};
  if (realtime_family(clk)) abs = deadline_to_real(abs, conv);
  return real(s, clk, abs);
}

int timerfd_create(int clk, int flags) {
  static const auto real = next<int (*)(int, int)>("timerfd_create");
  const int fd = real(clk, flags);
  if (fd >= 0 && fd < kMaxFd) g_realtime_timerfd[fd].store(realtime_family(clk), std::memory_order_relaxed);
  return fd;
}

int timerfd_settime(int fd, int flags, const struct itimerspec* nv, struct itimerspec* old) {
  static const auto real = next<int (*)(int, int, const struct itimerspec*, struct itimerspec*)>("timerfd_settime");
  struct itimerspec conv {};
  if (g_active && nv != nullptr && (flags & TFD_TIMER_ABSTIME) != 0 && fd >= 0 && fd < kMaxFd &&
      g_realtime_timerfd[fd].load(std::memory_order_relaxed) && (nv->it_value.tv_sec != 0 || nv->it_value.tv_nsec != 0)) {
    conv = *nv;
    deadline_to_real(&nv->it_value, conv.it_value);
    nv = &conv;
  }
  return real(fd, flags, nv, old);
}

int timerfd_gettime(int fd, struct itimerspec* cur) {
  static const auto real = next<int (*)(int, struct itimerspec*)>("timerfd_gettime");
  return real(fd, cur);  // relative remaining time: the same on both clocks
}

// The boot id (a second host's identity). The mode argument is read only with O_CREAT/O_TMPFILE.
#define EDGEFLY_OPEN_MODE(flags, mode)                                        \
  mode_t mode = 0;                                                            \
  if (((flags) & O_CREAT) != 0 || ((flags) & __O_TMPFILE) == __O_TMPFILE) {   \
    va_list ap;                                                               \
    va_start(ap, flags);                                                      \
    mode = static_cast<mode_t>(va_arg(ap, int));                              \
    va_end(ap);                                                               \
  }

int open(const char* path, int flags, ...) {
  static const auto real = next<int (*)(const char*, int, ...)>("open");
  EDGEFLY_OPEN_MODE(flags, mode)
  if (is_boot_id(path)) return boot_id_fd();
  return real(path, flags, mode);
}

int open64(const char* path, int flags, ...) {
  static const auto real = next<int (*)(const char*, int, ...)>("open64");
  EDGEFLY_OPEN_MODE(flags, mode)
  if (is_boot_id(path)) return boot_id_fd();
  return real(path, flags, mode);
}

int openat(int dir, const char* path, int flags, ...) {
  static const auto real = next<int (*)(int, const char*, int, ...)>("openat");
  EDGEFLY_OPEN_MODE(flags, mode)
  if (is_boot_id(path)) return boot_id_fd();
  return real(dir, path, flags, mode);
}

int openat64(int dir, const char* path, int flags, ...) {
  static const auto real = next<int (*)(int, const char*, int, ...)>("openat64");
  EDGEFLY_OPEN_MODE(flags, mode)
  if (is_boot_id(path)) return boot_id_fd();
  return real(dir, path, flags, mode);
}

FILE* fopen(const char* path, const char* mode) {
  static const auto real = next<FILE* (*)(const char*, const char*)>("fopen");
  if (is_boot_id(path)) {
    const int fd = boot_id_fd();
    return fd < 0 ? nullptr : fdopen(fd, "r");
  }
  return real(path, mode);
}

FILE* fopen64(const char* path, const char* mode) {
  static const auto real = next<FILE* (*)(const char*, const char*)>("fopen64");
  if (is_boot_id(path)) {
    const int fd = boot_id_fd();
    return fd < 0 ? nullptr : fdopen(fd, "r");
  }
  return real(path, mode);
}

}  // extern "C"
