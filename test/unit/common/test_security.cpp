// security::find_problems: the start-up checks every secure component runs before Fast DDS reads its
// material (components/common/src/security.cpp, docs/security.md). A valid PKI from scripts/make-pki
// (made once, at test time, with openssl) passes for every role; each test breaks one thing in a
// copy and checks the verdict (exactly the expected problems) and the message (what it names).
#include "edgefly/common/params.hpp"
#include "edgefly/common/security.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using edgefly::security::Material;

namespace {

constexpr int kDomain = 5;           // inside the PKI's domains (made with --domains 0-100)
constexpr int kUncoveredDomain = 150;
constexpr std::time_t kDay_s = 86400;

std::string read(const fs::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
std::string uri(const fs::path& p) { return "file://" + p.string(); }
std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += "\n  - " + x;
  return s.empty() ? " (none)" : s;
}

class SecurityChecks : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/edgefly-security-test-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    fs::permissions(root_, fs::perms::owner_all | fs::perms::group_exec | fs::perms::others_exec);
    const std::string cmd = std::string(EDGEFLY_SOURCE_DIR) + "/scripts/make-pki " + (root_ / "pki").string() +
                            " --days 2 --domains 0-100 > " + (root_ / "make-pki.log").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << read(root_ / "make-pki.log");
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  /// A copy of the valid PKI to break.
  fs::path variant(const std::string& name) {
    const fs::path d = root_ / name;
    fs::remove_all(d);
    fs::copy(root_ / "pki", d, fs::copy_options::recursive);
    return d;
  }
  /// The properties a component with `role` hands to Fast DDS for dds.security_dir=dir (dds.cpp).
  static Material material(const fs::path& dir, const std::string& role = "mpc") {
    Material m;
    m.identity_ca = uri(dir / "ca_cert.pem");
    m.identity_certificate = uri(dir / (role + "_cert.pem"));
    m.private_key = uri(dir / (role + "_key.pem"));
    m.permissions_ca = uri(dir / "ca_cert.pem");
    m.governance = uri(dir / "governance.smime");
    m.permissions = uri(dir / (role + "_permissions.smime"));
    return m;
  }
  static std::vector<std::string> problems(const Material& m, int domain = kDomain,
                                           std::time_t now = std::time(nullptr)) {
    return edgefly::security::find_problems(m, domain, now);
  }
  /// Signs DIR/DOC.xml again with DIR's CA into DIR/DOC.smime, as scripts/make-pki does.
  static void resign(const fs::path& dir, const std::string& doc) {
    const std::string cmd = "openssl smime -sign -text -in " + (dir / (doc + ".xml")).string() + " -out " +
                            (dir / (doc + ".smime")).string() + " -signer " + (dir / "ca_cert.pem").string() +
                            " -inkey " + (dir / "private/ca_key.pem").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  /// Replaces `from` (a regex) in DIR/DOC.xml and signs it again.
  static void edit(const fs::path& dir, const std::string& doc, const std::string& from, const std::string& to) {
    const fs::path p = dir / (doc + ".xml");
    const std::string before = read(p);
    const std::string after = std::regex_replace(before, std::regex(from), to);
    ASSERT_NE(before, after) << from << " not found in " << p;
    write(p, after);
    resign(dir, doc);
  }

  static fs::path root_;
};
fs::path SecurityChecks::root_;

/// Exactly one problem, containing every one of `parts`.
void expect_one(const std::vector<std::string>& found, std::initializer_list<std::string> parts) {
  ASSERT_EQ(found.size(), 1u) << "problems:" << joined(found);
  for (const auto& part : parts) EXPECT_NE(found[0].find(part), std::string::npos) << "'" << part << "' not in: " << found[0];
}
/// Some problem contains every one of `parts`.
void expect_some(const std::vector<std::string>& found, std::initializer_list<std::string> parts) {
  for (const auto& p : found) {
    bool all = true;
    for (const auto& part : parts) all = all && p.find(part) != std::string::npos;
    if (all) return;
  }
  std::string want;
  for (const auto& part : parts) want += " '" + part + "'";
  ADD_FAILURE() << "no problem contains" << want << "; problems:" << joined(found);
}

/// find_problems() as uid/gid 65534 (nobody), in a child process: root reads every file, so a file
/// this process cannot read exists only for another user. Runs in this process when not root.
std::vector<std::string> problems_as_nobody(const Material& m) {
  if (::geteuid() != 0) return edgefly::security::find_problems(m, kDomain, std::time(nullptr));
  int fd[2];
  if (::pipe(fd) != 0) return {"pipe failed"};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fd[0]);
    std::string out;
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) {
      out = "setuid failed";
    } else {
      for (const auto& p : edgefly::security::find_problems(m, kDomain, std::time(nullptr))) out += p + '\n';
    }
    const ssize_t n = ::write(fd[1], out.data(), out.size());
    ::_exit(n == static_cast<ssize_t>(out.size()) ? 0 : 1);
  }
  ::close(fd[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  ::close(fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return {"child failed: " + text};
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);) out.push_back(line);
  return out;
}
std::string uid_seen() { return ::geteuid() == 0 ? "65534" : std::to_string(::geteuid()); }

}  // namespace

// The positive control of every test below: the untouched material passes, for every role.
TEST_F(SecurityChecks, ValidMaterialPassesForEveryRole) {
  const auto roles = edgefly::security::roles_in((root_ / "pki").string());
  ASSERT_GE(roles.size(), 10u);
  for (const auto& role : roles) {
    const auto found = problems(material(root_ / "pki", role));
    EXPECT_TRUE(found.empty()) << role << joined(found);
  }
  // The other CA's material is consistent in itself (what makes it a fair intruder).
  EXPECT_TRUE(problems(material(root_ / "pki/other_ca")).empty()) << joined(problems(material(root_ / "pki/other_ca")));
}

TEST_F(SecurityChecks, RolesAndSubject) {
  const auto roles = edgefly::security::roles_in((root_ / "pki").string());
  for (const char* r : {"command_relay", "mpc", "recorder", "rogue", "state_publisher"})
    EXPECT_NE(std::find(roles.begin(), roles.end(), r), roles.end()) << r;
  EXPECT_EQ(std::find(roles.begin(), roles.end(), "ca"), roles.end());
  EXPECT_TRUE(std::is_sorted(roles.begin(), roles.end()));
  EXPECT_EQ(edgefly::security::certificate_subject_rfc2253((root_ / "pki/mpc_cert.pem").string()), "CN=mpc,O=edgefly,C=SE");
  EXPECT_EQ(edgefly::security::certificate_subject_rfc2253((root_ / "pki/governance.xml").string()), "");
  EXPECT_EQ(edgefly::security::certificate_subject_rfc2253((root_ / "nowhere.pem").string()), "");
}

TEST_F(SecurityChecks, PropertyNotSet) {
  Material m = material(root_ / "pki");
  m.identity_ca = "";
  // The certificate cannot be checked against a CA that is not there; nothing else is affected.
  expect_one(problems(m), {"identity_ca: not set"});
}

TEST_F(SecurityChecks, UriThatIsNotFileUri) {
  Material m = material(root_ / "pki");
  m.identity_ca = "file:" + (root_ / "pki/ca_cert.pem").string();
  expect_one(problems(m), {"identity_ca: '" + m.identity_ca + "' is not a file:// URI", "Unsupported URI format",
                           "Fix: write file://" + (root_ / "pki/ca_cert.pem").string()});
}

TEST_F(SecurityChecks, InlineAndTokenUrisAreLeftToFastDds) {
  Material m = material(root_ / "pki");
  m.private_key = "pkcs11:object=mpc_key";  // a key in a token: cannot be read here, not a mistake
  EXPECT_TRUE(problems(m).empty()) << joined(problems(m));
}

TEST_F(SecurityChecks, MissingFileNamesTheRolesThatExist) {
  const auto dir = root_ / "pki";
  Material m = material(dir);
  m.identity_certificate = uri(dir / "nobody_cert.pem");
  // Without a certificate its key and grant are not checked: one problem.
  expect_one(problems(m),
             {"identity_certificate: cannot read " + (dir / "nobody_cert.pem").string(), "(identities in " + dir.string() + ":",
              " mpc ", " recorder ", "pick an existing role with dds.security_role"});
}

TEST_F(SecurityChecks, FileThisProcessCannotRead) {
  const auto d = variant("unreadable");
  fs::permissions(d, fs::perms::owner_all | fs::perms::group_exec | fs::perms::others_exec);
  if (::geteuid() != 0) fs::permissions(d / "mpc_key.pem", fs::perms::none);
  // As nobody the key (mode 600, this user's) is unreadable; the rest is world-readable.
  expect_one(problems_as_nobody(material(d)),
             {"private_key: " + (d / "mpc_key.pem").string() + " exists but this process (uid " + uid_seen() +
                  ") cannot read it",
              "scripts/make-pki DIR --owner " + uid_seen()});
}

TEST_F(SecurityChecks, FolderThisProcessCannotSearch) {
  const auto d = variant("unsearchable");
  fs::permissions(d, ::geteuid() == 0 ? fs::perms::owner_all : fs::perms::none);
  const auto found = problems_as_nobody(material(d));
  fs::permissions(d, fs::perms::owner_all);
  // Every file is out of reach: one problem each, naming the folder; not an exception.
  ASSERT_EQ(found.size(), 6u) << joined(found);
  for (const auto& p : found) EXPECT_NE(p.find("cannot search " + d.string()), std::string::npos) << p;
}

TEST_F(SecurityChecks, NotACertificate) {
  const auto d = variant("not_pem");
  write(d / "mpc_cert.pem", "not a certificate\n");
  // Without a certificate its key and grant cannot be checked: one problem, not three.
  expect_one(problems(material(d)), {"identity certificate " + (d / "mpc_cert.pem").string() + ": not a PEM X.509 certificate"});
}

TEST_F(SecurityChecks, Expired) {
  const auto now = std::time(nullptr) + 10 * kDay_s;  // the material is valid for 2 days
  const auto found = problems(material(root_ / "pki"), kDomain, now);
  ASSERT_EQ(found.size(), 3u) << joined(found);  // the CA (once, identity and permissions), the certificate, the grant
  expect_some(found, {"identity CA", "expired on", "Fix: issue new material (scripts/make-pki DIR --force)"});
  expect_some(found, {"identity certificate", "mpc_cert.pem: expired on"});
  expect_some(found, {"grant 'CN=mpc,O=edgefly,C=SE' is valid from", "not now", "Fast DDS then finds no grant"});
}

TEST_F(SecurityChecks, NotYetValid) {
  const auto now = std::time(nullptr) - 10 * kDay_s;
  const auto found = problems(material(root_ / "pki"), kDomain, now);
  ASSERT_EQ(found.size(), 3u) << joined(found);
  expect_some(found, {"identity CA", "not valid before", "this host's clock says", "Fix: correct the clock (NTP)"});
  expect_some(found, {"mpc_cert.pem: not valid before"});
  expect_some(found, {"grant 'CN=mpc,O=edgefly,C=SE' is valid from"});
}

TEST_F(SecurityChecks, CertificateOfAnotherCa) {
  Material m = material(root_ / "pki");
  m.identity_certificate = uri(root_ / "pki/other_ca/mpc_cert.pem");
  m.private_key = uri(root_ / "pki/other_ca/mpc_key.pem");
  // Same subject as the real mpc, so the grant matches: only the signature chain is wrong.
  expect_one(problems(m), {"identity certificate " + (root_ / "pki/other_ca/mpc_cert.pem").string(),
                           "issuer 'CN=not the edgefly CA,O=edgefly,C=SE'", "does not verify against the identity CA",
                           "unable to get local issuer certificate", "Fix: use the ca_cert.pem of the PKI that issued"});
}

TEST_F(SecurityChecks, KeyOfAnotherIdentity) {
  Material m = material(root_ / "pki");
  m.private_key = uri(root_ / "pki/recorder_key.pem");
  expect_one(problems(m), {"private_key " + (root_ / "pki/recorder_key.pem").string() + " does not match the identity certificate",
                           "Fix: use the key created together with that certificate"});
}

TEST_F(SecurityChecks, KeyNotUsable) {
  const auto d = variant("bad_key");
  write(d / "mpc_key.pem", "garbage\n");
  expect_one(problems(material(d)), {"private_key " + (d / "mpc_key.pem").string() + ": not an unencrypted PEM private key"});
  // An encrypted key is refused as well, and never prompts for a password.
  const std::string cmd = "openssl pkey -in " + (root_ / "pki/mpc_key.pem").string() + " -aes256 -passout pass:secret -out " +
                          (d / "mpc_key.pem").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  expect_one(problems(material(d)), {"not an unencrypted PEM private key"});
}

TEST_F(SecurityChecks, GovernanceNotSigned) {
  Material m = material(root_ / "pki");
  m.governance = uri(root_ / "pki/governance.xml");
  expect_one(problems(m), {(root_ / "pki/governance.xml").string() + ": not an S/MIME signed document",
                           "Fix: sign the XML with openssl smime -sign -text"});
}

TEST_F(SecurityChecks, DocumentsSignedByAnotherCa) {
  Material m = material(root_ / "pki");
  m.governance = uri(root_ / "pki/other_ca/governance.smime");
  expect_one(problems(m), {"other_ca/governance.smime: signature does not verify with the permissions CA " +
                           (root_ / "pki/ca_cert.pem").string()});
  m = material(root_ / "pki");
  m.permissions = uri(root_ / "pki/other_ca/mpc_permissions.smime");
  expect_one(problems(m), {"other_ca/mpc_permissions.smime: signature does not verify with the permissions CA"});
}

TEST_F(SecurityChecks, SignedDocumentsThatAreNotXml) {
  auto d = variant("bad_governance_xml");
  write(d / "governance.xml", "<dds><domain_access_rules>\n");
  resign(d, "governance");
  expect_one(problems(material(d)), {"governance.smime: the signed governance is not valid XML"});
  d = variant("bad_permissions_xml");
  write(d / "mpc_permissions.xml", "<dds><permissions><grant>\n");
  resign(d, "mpc_permissions");
  expect_one(problems(material(d)), {"mpc_permissions.smime: the signed permissions are not valid XML"});
}

TEST_F(SecurityChecks, DomainNotCovered) {
  const auto found = problems(material(root_ / "pki"), kUncoveredDomain);
  ASSERT_EQ(found.size(), 2u) << joined(found);
  expect_some(found, {"governance.smime: no <domain_rule> covers domain 150", "scripts/make-pki DIR --domains MIN-MAX"});
  expect_some(found, {"grant 'CN=mpc,O=edgefly,C=SE' has no <allow_rule> for domain 150"});
}

TEST_F(SecurityChecks, SingleDomainIdAndDefaultAllow) {
  const auto d = variant("one_domain");
  edit(d, "mpc_permissions", "<id_range><min>0</min><max>100</max></id_range>", "<id>5</id>");
  EXPECT_TRUE(problems(material(d), 5).empty()) << joined(problems(material(d), 5));
  expect_one(problems(material(d), 6), {"has no <allow_rule> for domain 6"});
  edit(d, "mpc_permissions", "<default>DENY</default>", "<default>ALLOW</default>");
  EXPECT_TRUE(problems(material(d), 6).empty()) << joined(problems(material(d), 6));
}

TEST_F(SecurityChecks, SubjectInTheWrongOrder) {
  const auto d = variant("order");
  edit(d, "mpc_permissions", "<subject_name>CN=mpc,O=edgefly,C=SE</subject_name>",
       "<subject_name>C=SE, O=edgefly, CN=mpc</subject_name>");
  expect_one(problems(material(d)), {"<subject_name>C=SE, O=edgefly, CN=mpc</subject_name> names this certificate in the wrong order",
                                     "Fix: write <subject_name>CN=mpc,O=edgefly,C=SE</subject_name> and sign again"});
}

TEST_F(SecurityChecks, NoGrantForTheSubject) {
  Material m = material(root_ / "pki");
  m.permissions = uri(root_ / "pki/recorder_permissions.smime");
  expect_one(problems(m), {"no <grant> for this certificate's subject 'CN=mpc,O=edgefly,C=SE'",
                           "grants: 'CN=recorder,O=edgefly,C=SE'", "Fix: use the permissions of the same role"});
}

TEST_F(SecurityChecks, GrantValidity) {
  auto d = variant("no_validity");
  edit(d, "mpc_permissions", "<validity>[\\s\\S]*?</validity>", "");
  expect_one(problems(material(d)), {"grant 'CN=mpc,O=edgefly,C=SE' lacks a <validity> with not_before/not_after"});
  d = variant("grant_expired");
  edit(d, "mpc_permissions", "<not_after>[^<]*</not_after>", "<not_after>2020-01-01T00:00:00</not_after>");
  // The certificates are valid: only the grant is out of date.
  expect_one(problems(material(d)), {"is valid from", "to 2020-01-01T00:00:00 (UTC), not now", "Fix: issue new permissions"});
}

TEST_F(SecurityChecks, CheckOrThrowListsEveryProblem) {
  Material m = material(root_ / "pki");
  m.private_key = uri(root_ / "pki/recorder_key.pem");
  m.governance = uri(root_ / "pki/governance.xml");
  try {
    edgefly::security::check_or_throw(m, kDomain, "dds.security_dir=X, role mpc");
    FAIL() << "no exception";
  } catch (const edgefly::params::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("DDS Security (dds.security_dir=X, role mpc): 2 problems in the security material"), std::string::npos) << what;
    EXPECT_NE(what.find("\n  - private_key"), std::string::npos) << what;
    EXPECT_NE(what.find("\n  - " + (root_ / "pki/governance.xml").string() + ": not an S/MIME"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(edgefly::security::check_or_throw(material(root_ / "pki"), kDomain, "valid"));
}
