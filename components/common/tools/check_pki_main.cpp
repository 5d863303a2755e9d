// edgefly-check-pki: the DDS Security start-up checks of every secure component
// (security::find_problems, components/common/src/security.cpp) over a folder made by
// scripts/make-pki, for every role in it or the roles named. scripts/check-pki calls it.
//   edgefly-check-pki DIR [ROLE...] [--days N] [--domain D]
// Per role: the material is checked now and again N days ahead (default 7: "expires within N days"),
// with the permissions for DDS domain D (default 0). Exit 0 all good, 1 problems, 2 usage.
#include "edgefly/common/security.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  namespace sec = edgefly::security;
  int days = 7, domain = 0;
  std::string dir;
  std::vector<std::string> roles;
  CLI::App cli{"Checks the DDS Security material in DIR (scripts/make-pki) with the checks every edgefly component\n"
               "runs at start: per ROLE the certificate signed by DIR/ca_cert.pem and valid now and for N more\n"
               "days, the key matching it, governance and permissions signed by the CA, a grant naming the\n"
               "certificate's subject in RFC 2253 order (CN first) that allows domain D.\n"
               "Exit 0 all good, 1 problems, 2 usage.",
               "check-pki"};
  cli.add_option("DIR", dir, "folder made by scripts/make-pki (DIR/ca_cert.pem needed)")->required();
  cli.add_option("ROLE", roles, "roles to check (default: every DIR/ROLE_cert.pem)");
  cli.add_option("--days", days, "also check the material N days ahead (\"expires within N days\")")
      ->check(CLI::Range(0, 3650))->capture_default_str();
  cli.add_option("--domain", domain, "DDS domain the permissions must allow")->check(CLI::Range(0, 232))->capture_default_str();
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    cli.exit(e);
    return 2;
  }
  const std::string ca = (std::filesystem::path(dir) / "ca_cert.pem").string();
  if (!std::filesystem::is_regular_file(ca)) {
    std::fprintf(stderr, "check-pki: DIR/ca_cert.pem needed ('%s'): is DIR a folder made by scripts/make-pki?\n", ca.c_str());
    return 2;
  }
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
