// edgefly-udp-pingpong: the raw-UDP baseline for the loop's transport time. Two processes (a forked
// echo child and the pinger) exchange a 200-byte datagram over loopback at a fixed rate; prints the
// round trip median / p99 / max in microseconds, and JSON with --json. Run it in the same time window
// as a flight so both see the same machine load.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "edgefly/common/stats.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <thread>
#include <vector>

namespace {
long long now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
int bound_socket(int port) {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    std::perror("bind");
    std::exit(1);
  }
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Raw UDP ping-pong between two processes on loopback (baseline for DDS latency)", "edgefly-udp-pingpong"};
  int samples = 3000, port = 21999;
  double rate_hz = 100.0;
  std::string json;
  app.add_option("--samples", samples, "round trips to measure")->check(CLI::Range(10, 10000000));
  app.add_option("--rate", rate_hz, "round trips per second")->check(CLI::Range(1.0, 100000.0));
  app.add_option("--port", port, "echo port on 127.0.0.1 (and port+1 for the pinger)")->check(CLI::Range(1024, 65000));
  app.add_option("--json", json, "write the figures as JSON to this file");
  CLI11_PARSE(app, argc, argv);

  const pid_t child = fork();
  if (child == 0) {  // echo
    const int s = bound_socket(port);
    char buf[2048];
    for (;;) {
      sockaddr_in from{};
      socklen_t len = sizeof(from);
      const ssize_t n = recvfrom(s, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n > 0) sendto(s, buf, static_cast<size_t>(n), 0, reinterpret_cast<sockaddr*>(&from), len);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int s = bound_socket(port + 1);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(static_cast<uint16_t>(port));
  char msg[200];
  std::memset(msg, 'x', sizeof(msg));
  std::vector<double> rtt_us;
  int lost = 0;
  const long long period = static_cast<long long>(1e9 / rate_hz);
  long long next = now_ns();
  for (int i = 0; i < samples; ++i) {
    next += period;
    const long long t0 = now_ns();
    sendto(s, msg, sizeof(msg), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to));
    pollfd p{s, POLLIN, 0};
    if (poll(&p, 1, 100) == 1) {
      char buf[2048];
      recv(s, buf, sizeof(buf), 0);
      rtt_us.push_back(static_cast<double>(now_ns() - t0) * 1e-3);
    } else {
      ++lost;
    }
    const long long wait = next - now_ns();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  // The statistics every edgefly table uses: over no round trip they are NaN (null in the JSON), not 0.
  const edgefly::stats::Stats rtt = edgefly::stats::summarize(rtt_us);
  std::printf("raw UDP ping-pong, %zu round trips at %.0f Hz, 200 B: median %.1f us, p99 %.1f us, max %.1f us, lost %d\n",
              rtt.count, rate_hz, rtt.median, rtt.p99, rtt.max, lost);
  if (!json.empty())
    std::ofstream(json) << nlohmann::json{{"samples", rtt.count}, {"median_us", rtt.median}, {"p99_us", rtt.p99},
                                          {"max_us", rtt.max}, {"lost", lost}}.dump() << "\n";
  return 0;
}
