// edgefly-check-pki: the DDS Security start-up checks of every secure component
// (security::find_problems, components/common/src/security.cpp) over a folder made by
// scripts/make-pki, for every role in it or the roles named. scripts/check-pki calls it.
//   edgefly-check-pki DIR [ROLE...] [--days N] [--domain D]
// Per role: the material is checked now and again N days ahead (default 7: "expires within N days"),
// with the permissions for DDS domain D (default 0). Exit 0 all good, 1 problems, 2 usage.
#include "edgefly/common/security.hpp"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: check-pki DIR [ROLE...] [--days N] [--domain D] (DIR/ca_cert.pem needed)\n"
    "  Checks the DDS Security material in DIR (scripts/make-pki) with the checks every edgefly component\n"
    "  runs at start: per ROLE (default: every DIR/ROLE_cert.pem) the certificate signed by DIR/ca_cert.pem\n"
    "  and valid now and for N more days (default 7), the key matching it, governance and permissions\n"
    "  signed by the CA, a grant naming the certificate's subject in RFC 2253 order (CN first) that allows\n"
    "  domain D (default 0). Exit 0 all good, 1 problems, 2 usage.\n";

int usage_error(const std::string& what) {
  std::fprintf(stderr, "check-pki: %s\n%s", what.c_str(), kUsage);
  return 2;
}

bool parse_int(const std::string& s, int lo, int hi, int& out) {
  try {
    std::size_t n = 0;
    const long v = std::stol(s, &n);
    if (n != s.size() || v < lo || v > hi) return false;
    out = static_cast<int>(v);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  namespace sec = edgefly::security;
  int days = 7, domain = 0;
  std::string dir;
  std::vector<std::string> roles;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (a == "--days" || a == "--domain") {
      int& into = a == "--days" ? days : domain;
      if (i + 1 >= argc || !parse_int(argv[i + 1], 0, a == "--days" ? 3650 : 232, into))
        return usage_error(a + " takes a whole number (--days 0..3650, --domain 0..232), got '" +
                           (i + 1 < argc ? std::string(argv[i + 1]) : std::string()) + "'");
      ++i;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option '" + a + "'");
    } else if (dir.empty()) {
      dir = a;
    } else {
      roles.push_back(a);
    }
  }
  const std::string ca = (std::filesystem::path(dir) / "ca_cert.pem").string();
  if (dir.empty() || !std::filesystem::is_regular_file(ca)) return usage_error("DIR/ca_cert.pem needed ('" + ca + "')");
  if (roles.empty()) roles = sec::roles_in(dir);

  std::size_t problems = 0;
  const std::string ca_subject = sec::certificate_subject_rfc2253(ca);
  std::printf("CA %s: subject=%s\n", ca.c_str(), ca_subject.empty() ? "(unreadable)" : ca_subject.c_str());
  const std::time_t now = std::time(nullptr);
  for (const auto& role : roles) {
    std::printf("role %s:\n", role.c_str());
    const sec::Material m = sec::material_in(dir, role);
    const auto found_now = sec::find_problems(m, domain, now);
    for (const auto& p : found_now) std::printf("  FAIL %s\n", p.c_str());
    // Ahead: what is fine now but not in `days` days (a certificate or grant that runs out).
    const std::set<std::string> seen(found_now.begin(), found_now.end());
    const std::time_t later = now + static_cast<std::time_t>(days) * 86400;
    char later_utc[32] = "";
    std::tm tm{};
    if (gmtime_r(&later, &tm)) std::strftime(later_utc, sizeof later_utc, "%Y-%m-%d %H:%M", &tm);
    std::size_t ahead = 0;
    for (const auto& p : sec::find_problems(m, domain, later))
      if (!seen.count(p)) {
        std::printf("  FAIL within %d days (checked as of %s UTC): %s\n", days, later_utc, p.c_str());
        ++ahead;
      }
    problems += found_now.size() + ahead;
    if (found_now.empty() && ahead == 0) {
      const std::string subject = sec::certificate_subject_rfc2253(m.identity_certificate.substr(7));
      std::printf("  ok   certificate '%s' signed by the CA, key matches, governance and permissions signed by the CA,"
                  " grant for '%s' in domain %d; valid now and for %d more days\n",
                  subject.c_str(), subject.c_str(), domain, days);
    }
  }
  if (roles.empty()) {
    std::printf("  FAIL no ROLE_cert.pem in %s\n", dir.c_str());
    ++problems;
  }
  if (problems == 0)
    std::printf("check-pki: %s OK (%zu roles)\n", dir.c_str(), roles.size());
  else
    std::printf("check-pki: %zu problem(s)\n", problems);
  return problems == 0 ? 0 : 1;
}
