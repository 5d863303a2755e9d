// edgefly-clock-shim-probe: checks libedgefly-clock-shim.so from inside a process it is preloaded
// into. The kernel's own clocks are read with raw syscalls (the shim cannot see those), so the probe
// compares what libc returns with the truth: realtime moved by offset + drift from the anchor (the
// same EDGEFLY_CLOCK_* variables the shim reads), monotonic untouched, and every absolute realtime
// wait ending after its interval on the shifted clock (not offset early or late, not EINVAL).
// Prints one line per check; exit 0 when all pass, 1 otherwise. Without the shim preloaded and a
// non-zero offset set, it fails (the ctest unit.clock_shim.without_preload shows that it can).
#include <fcntl.h>
#include <pthread.h>
#include <semaphore.h>
#include <sys/syscall.h>
#include <sys/time.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>

namespace {

constexpr int64_t kNsPerS = 1000000000LL;
int g_failures = 0;

void check(bool ok, const char* name, const std::string& detail) {
  std::printf("%s %s: %s\n", ok ? "ok  " : "FAIL", name, detail.c_str());
  if (!ok) ++g_failures;
}

int64_t kernel_ns(clockid_t c) {
  timespec ts{};
  syscall(SYS_clock_gettime, c, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}
int64_t libc_ns(clockid_t c) {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}
timespec ts_of(int64_t ns) { return timespec{static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)}; }

double env_double(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::strtod(v, nullptr) : 0.0;
}

// What the shifted clock should read at kernel realtime real_ns.
long double expected_shifted(int64_t real_ns, int64_t anchor_ns) {
  const long double d = env_double("EDGEFLY_CLOCK_DRIFT_PPM") * 1e-6L;
  return static_cast<long double>(real_ns) + env_double("EDGEFLY_CLOCK_OFFSET_S") * 1e9L +
         d * static_cast<long double>(real_ns - anchor_ns);
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char text[200];
  std::snprintf(text, sizeof text, f, a, b, c);
  return text;
}

// A wait on the shifted realtime clock 50 ms ahead must take about 50 ms of monotonic time.
constexpr int64_t kWaitNs = 50 * 1000000LL;
void check_wait(const char* name, int rc, int want_rc, int64_t mono_before) {
  const double took_ms = static_cast<double>(kernel_ns(CLOCK_MONOTONIC) - mono_before) * 1e-6;
  check(rc == want_rc && took_ms >= 45.0 && took_ms < 1000.0, name,
        fmt("rc %.0f (want %.0f), took %.1f ms (want 50 ms)", rc, want_rc, took_ms));
}

}  // namespace

int main() {
  const char* anchor_env = std::getenv("EDGEFLY_CLOCK_ANCHOR_NS");
  const int64_t anchor_ns = anchor_env != nullptr && *anchor_env != '\0' ? std::strtoll(anchor_env, nullptr, 10)
                                                                         : kernel_ns(CLOCK_REALTIME);

  // 1. Realtime reads: clock_gettime (and _COARSE), gettimeofday, time.
  const int64_t before = kernel_ns(CLOCK_REALTIME);
  const int64_t shifted = libc_ns(CLOCK_REALTIME);
  const int64_t after = kernel_ns(CLOCK_REALTIME);
  const long double lo = expected_shifted(before, anchor_ns), hi = expected_shifted(after, anchor_ns);
  check(shifted >= lo - 1000 && shifted <= hi + 1000, "clock_gettime(CLOCK_REALTIME)",
        fmt("shifted - real %.6f s, expected %.6f s (+- %.0f us)", static_cast<double>(shifted - before) * 1e-9,
            static_cast<double>(lo - before) * 1e-9, static_cast<double>(after - before) * 1e-3));
  const int64_t coarse = libc_ns(CLOCK_REALTIME_COARSE);
  check(std::fabs(static_cast<double>(coarse - libc_ns(CLOCK_REALTIME))) < 20e6, "clock_gettime(CLOCK_REALTIME_COARSE)",
        fmt("%.3f ms from the shifted CLOCK_REALTIME", static_cast<double>(coarse - libc_ns(CLOCK_REALTIME)) * 1e-6));
  timeval tv{};
  gettimeofday(&tv, nullptr);
  const int64_t tv_ns = static_cast<int64_t>(tv.tv_sec) * kNsPerS + tv.tv_usec * 1000LL;
  check(std::fabs(static_cast<double>(tv_ns - libc_ns(CLOCK_REALTIME))) < 5e6, "gettimeofday",
        fmt("%.3f ms from the shifted CLOCK_REALTIME", static_cast<double>(tv_ns - libc_ns(CLOCK_REALTIME)) * 1e-6));
  const time_t t = time(nullptr);
  check(std::llabs(static_cast<long long>(t) - libc_ns(CLOCK_REALTIME) / kNsPerS) <= 1, "time",
        fmt("%.0f s vs the shifted %.0f s", static_cast<double>(t), static_cast<double>(libc_ns(CLOCK_REALTIME) / kNsPerS)));

  // 2. Monotonic clocks untouched.
  const int64_t m0 = kernel_ns(CLOCK_MONOTONIC), m = libc_ns(CLOCK_MONOTONIC), m1 = kernel_ns(CLOCK_MONOTONIC);
  check(m >= m0 && m <= m1, "clock_gettime(CLOCK_MONOTONIC) untouched", fmt("libc - kernel %.0f ns", static_cast<double>(m - m0)));
  const int64_t b0 = kernel_ns(CLOCK_BOOTTIME), b = libc_ns(CLOCK_BOOTTIME), b1 = kernel_ns(CLOCK_BOOTTIME);
  check(b >= b0 && b <= b1, "clock_gettime(CLOCK_BOOTTIME) untouched", fmt("libc - kernel %.0f ns", static_cast<double>(b - b0)));

  // 3. Drift: over 500 ms of real time the shifted clock advances (1 + drift) times as far (best of
  // three: a preemption between the paired reads spoils one measurement, not a consistent error).
  {
    const double want = env_double("EDGEFLY_CLOCK_DRIFT_PPM");
    double ppm = NAN;
    for (int attempt = 0; attempt < 3 && !(std::fabs(ppm - want) < 20.0); ++attempt) {
      const int64_t r0 = kernel_ns(CLOCK_REALTIME), s0 = libc_ns(CLOCK_REALTIME);
      const timespec pause = ts_of(500 * 1000000LL);
      nanosleep(&pause, nullptr);
      const int64_t r1 = kernel_ns(CLOCK_REALTIME), s1 = libc_ns(CLOCK_REALTIME);
      ppm = (static_cast<double>(s1 - s0) / static_cast<double>(r1 - r0) - 1.0) * 1e6;
    }
    check(std::fabs(ppm - want) < 20.0, "drift", fmt("%.1f ppm measured over 500 ms, %.1f ppm set", ppm, want));
  }

  // 4. Absolute realtime waits: 50 ms ahead on the shifted clock.
  {
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const timespec d = ts_of(libc_ns(CLOCK_REALTIME) + kWaitNs);
    check_wait("clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME)", clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &d, nullptr), 0, mono);
  }
  {
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const timespec d = ts_of(libc_ns(CLOCK_MONOTONIC) + kWaitNs);
    check_wait("clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) untouched",
               clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &d, nullptr), 0, mono);
  }
  pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
  {
    pthread_cond_t cv = PTHREAD_COND_INITIALIZER;  // realtime, glibc's default
    pthread_mutex_lock(&mu);
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const timespec d = ts_of(libc_ns(CLOCK_REALTIME) + kWaitNs);
    int rc = 0;
    while ((rc = pthread_cond_timedwait(&cv, &mu, &d)) == 0) {
    }
    check_wait("pthread_cond_timedwait (realtime condvar)", rc, ETIMEDOUT, mono);
    pthread_mutex_unlock(&mu);
  }
  {
    pthread_condattr_t attr;
    pthread_condattr_init(&attr);
    pthread_condattr_setclock(&attr, CLOCK_MONOTONIC);
    pthread_cond_t cv;
    pthread_cond_init(&cv, &attr);
    pthread_mutex_lock(&mu);
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const timespec d = ts_of(libc_ns(CLOCK_MONOTONIC) + kWaitNs);
    int rc = 0;
    while ((rc = pthread_cond_timedwait(&cv, &mu, &d)) == 0) {
    }
    check_wait("pthread_cond_timedwait (monotonic condvar) untouched", rc, ETIMEDOUT, mono);
    pthread_mutex_unlock(&mu);
    pthread_cond_destroy(&cv);
  }
  {
    pthread_cond_t cv = PTHREAD_COND_INITIALIZER;
    pthread_mutex_lock(&mu);
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const timespec d = ts_of(libc_ns(CLOCK_REALTIME) + kWaitNs);
    int rc = 0;
    while ((rc = pthread_cond_clockwait(&cv, &mu, CLOCK_REALTIME, &d)) == 0) {
    }
    check_wait("pthread_cond_clockwait(CLOCK_REALTIME)", rc, ETIMEDOUT, mono);
    pthread_mutex_unlock(&mu);
  }
  {
    std::mutex m;
    std::condition_variable cv;
    std::unique_lock<std::mutex> lock(m);
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const auto st = cv.wait_until(lock, std::chrono::system_clock::now() + std::chrono::milliseconds(50));
    check_wait("std::condition_variable::wait_until(system_clock)", st == std::cv_status::timeout ? 0 : 1, 0, mono);
  }
  {
    pthread_mutex_lock(&mu);  // held: the timed lock must time out
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const timespec d = ts_of(libc_ns(CLOCK_REALTIME) + kWaitNs);
    pthread_mutex_t other = PTHREAD_MUTEX_INITIALIZER;
    pthread_mutex_lock(&other);
    struct Arg {
      pthread_mutex_t* m;
      timespec d;
      int rc;
    } arg{&other, d, 0};
    pthread_t th;
    pthread_create(
        &th, nullptr,
        [](void* p) -> void* {
          auto* a = static_cast<Arg*>(p);
          a->rc = pthread_mutex_timedlock(a->m, &a->d);
          return nullptr;
        },
        &arg);
    pthread_join(th, nullptr);
    check_wait("pthread_mutex_timedlock", arg.rc, ETIMEDOUT, mono);
    pthread_mutex_unlock(&other);
    pthread_mutex_unlock(&mu);
  }
  {
    sem_t sem;
    sem_init(&sem, 0, 0);
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    const timespec d = ts_of(libc_ns(CLOCK_REALTIME) + kWaitNs);
    const int rc = sem_timedwait(&sem, &d) == 0 ? 0 : errno;
    check_wait("sem_timedwait", rc, ETIMEDOUT, mono);
    sem_destroy(&sem);
  }
  {
    const int fd = timerfd_create(CLOCK_REALTIME, 0);
    itimerspec its{};
    its.it_value = ts_of(libc_ns(CLOCK_REALTIME) + kWaitNs);
    const int64_t mono = kernel_ns(CLOCK_MONOTONIC);
    timerfd_settime(fd, TFD_TIMER_ABSTIME, &its, nullptr);
    std::uint64_t n = 0;
    const int rc = read(fd, &n, sizeof n) == static_cast<ssize_t>(sizeof n) && n >= 1 ? 0 : 1;
    check_wait("timerfd_settime(CLOCK_REALTIME, TFD_TIMER_ABSTIME)", rc, 0, mono);
    close(fd);
  }

  // 5. The boot id, when the shim is told to be another host.
  if (const char* want = std::getenv("EDGEFLY_CLOCK_BOOT_ID"); want != nullptr && *want != '\0') {
    std::ifstream f("/proc/sys/kernel/random/boot_id");
    std::string id;
    std::getline(f, id);
    check(id == want, "boot_id (ifstream)", "read '" + id + "', want '" + want + "'");
    char buf[128] = {};
    const int fd = open("/proc/sys/kernel/random/boot_id", O_RDONLY);
    const ssize_t n = fd >= 0 ? read(fd, buf, sizeof buf - 1) : -1;
    if (fd >= 0) close(fd);
    check(n > 0 && std::string(buf, static_cast<std::size_t>(n)) == std::string(want) + "\n", "boot_id (open)",
          std::string("read '") + buf + "'");
  }
  std::printf("%s: %d failed\n", g_failures == 0 ? "PASS" : "FAIL", g_failures);
  return g_failures == 0 ? 0 : 1;
}
