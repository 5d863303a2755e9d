// Start-up checks of the DDS Security material (see security.hpp). Each check mirrors what Fast DDS
// 2.9.1's builtin plugins do (PKI-DH: X509_verify_cert against identity_ca; Access-Permissions:
// PKCS7_verify by permissions_ca, then an ordered, trimmed RFC 2253 compare of <subject_name>), so a
// mistake fails here with a message instead of inside create_participant without one.
#include "edgefly/common/security.hpp"

#include "edgefly/common/params.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

namespace edgefly::security {
namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
struct CertStackDeleter {
  void operator()(STACK_OF(X509) * s) const { sk_X509_free(s); }  // the certificates stay owned elsewhere
};

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no OpenSSL detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

std::string asn1_time(const ASN1_TIME* t) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(bio.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Fast DDS 2.9.1 splits both names at ',' and compares the trimmed pieces in order.
std::vector<std::string> rdn_tokens(const std::string& name) {
  std::vector<std::string> out;
  std::stringstream ss(name);
  std::string piece;
  while (std::getline(ss, piece, ',')) out.push_back(trim(piece));
  return out;
}

// "YYYY-MM-DDTHH:MM:SS" (xs:dateTime, taken as UTC like Fast DDS) -> UNIX s; nullopt if malformed.
std::optional<std::time_t> parse_datetime(const std::string& s) {
  std::tm tm{};
  int consumed = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                  &tm.tm_min, &tm.tm_sec, &consumed) != 6)
    return std::nullopt;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return timegm(&tm);
}

std::string format_utc(std::time_t t) {
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

const char* text_of(const tinyxml2::XMLElement* e, const char* child) {
  const auto* c = e ? e->FirstChildElement(child) : nullptr;
  return c && c->GetText() ? c->GetText() : nullptr;
}

// <domains><id>N</id> | <id_range><min>A</min><max>B</max></id_range> ...</domains>
bool domains_cover(const tinyxml2::XMLElement* domains, int domain_id) {
  if (!domains) return false;
  for (const auto* e = domains->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "id" && e->GetText() && std::atoi(e->GetText()) == domain_id) return true;
    if (tag == "id_range") {
      const char* lo = text_of(e, "min");
      const char* hi = text_of(e, "max");
      if ((!lo || std::atoi(lo) <= domain_id) && (!hi || domain_id <= std::atoi(hi))) return true;
    }
  }
  return false;
}

class Checker {
 public:
  Checker(const Material& m, int domain_id, std::time_t now) : m_(m), domain_id_(domain_id), now_(now) {}

  std::vector<std::string> run() {
    const auto ca_path = path_of("identity_ca", m_.identity_ca);
    const auto cert_path = path_of("identity_certificate", m_.identity_certificate);
    const auto key_path = path_of("private_key", m_.private_key);
    const auto pca_path = path_of("permissions_ca", m_.permissions_ca);
    const auto gov_path = path_of("governance", m_.governance);
    const auto perm_path = path_of("permissions", m_.permissions);

    X509Ptr ca = ca_path ? load_cert(*ca_path, "identity CA") : nullptr;
    X509Ptr cert = cert_path ? load_cert(*cert_path, "identity certificate") : nullptr;
    X509Ptr pca = pca_path ? load_cert(*pca_path, "permissions CA") : nullptr;
    if (ca) check_validity(*ca_path, ca.get(), "identity CA");
    if (pca && pca_path != ca_path) check_validity(*pca_path, pca.get(), "permissions CA");
    if (cert) check_validity(*cert_path, cert.get(), "identity certificate");
    if (ca && cert) check_issued_by(*cert_path, cert.get(), *ca_path, ca.get());
    if (key_path && cert) check_key(*key_path, *cert_path, cert.get());
    if (pca && gov_path) {
      if (auto xml = signed_content(*gov_path, *pca_path, pca.get())) check_governance(*gov_path, *xml);
    }
    if (pca && perm_path) {
      if (auto xml = signed_content(*perm_path, *pca_path, pca.get()); xml && cert)
        check_permissions(*perm_path, *xml, *cert_path, cert.get());
    }
    return problems_;
  }

 private:
  void problem(const std::string& s) { problems_.push_back(s); }

  // The file behind a property's URI; nullopt (and a problem) if it is not a readable file:// URI.
  // "data:," (inline) and "pkcs11:" (keys in a token) are valid for Fast DDS but cannot be checked here.
  std::optional<std::string> path_of(const std::string& what, const std::string& uri) {
    if (uri.empty()) {
      problem(what + ": not set (every builtin security plugin property is needed once security is on)");
      return std::nullopt;
    }
    if (uri.rfind("data:,", 0) == 0 || uri.rfind("pkcs11:", 0) == 0) return std::nullopt;
    if (uri.rfind("file://", 0) != 0) {
      problem(what + ": '" + uri + "' is not a file:// URI; Fast DDS rejects it as 'Unsupported URI format'. Fix: write file://" +
              std::filesystem::absolute(uri.rfind("file:", 0) == 0 ? uri.substr(5) : uri).string());
      return std::nullopt;
    }
    const std::string path = uri.substr(7);
    std::ifstream f(path);
    // The error_code form: the throwing exists() would end the checks with a bare "filesystem error"
    // when a folder on the way cannot be searched.
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    if (!f && ec == std::errc::permission_denied) {
      std::string dir = std::filesystem::path(path).parent_path().string();
      for (auto d = std::filesystem::path(path).parent_path(); !d.empty(); d = d.parent_path()) {
        if (::access(d.c_str(), X_OK) != 0) dir = d.string();  // the outermost folder this process cannot search
        if (d == d.root_path()) break;
      }
      problem(what + ": " + path + ": this process (uid " + std::to_string(::getuid()) + ") cannot search " + dir +
              ". Fix: let this user reach the material (chmod o+x on the folders, or scripts/make-pki DIR --owner " +
              std::to_string(::getuid()) + ":" + std::to_string(::getgid()) + " with DIR readable by it)");
      return std::nullopt;
    }
    if (!f && exists) {
      // Typical in containers: the material belongs to the user who ran make-pki, keys mode 600.
      problem(what + ": " + path + " exists but this process (uid " + std::to_string(::getuid()) +
              ") cannot read it. Fix: give the files to that user (scripts/make-pki DIR --owner " +
              std::to_string(::getuid()) + ":" + std::to_string(::getgid()) + ", or chown)");
      return std::nullopt;
    }
    if (!f) {
      std::string hint;
      const auto dir = std::filesystem::path(path).parent_path();
      if (const auto roles = roles_in(dir.string()); !roles.empty()) {
        hint = " (identities in " + dir.string() + ":";
        for (const auto& r : roles) hint += " " + r;
        hint += ")";
      }
      problem(what + ": cannot read " + path + hint +
              ". Fix: create the material with scripts/make-pki DIR, or pick an existing role with dds.security_role");
      return std::nullopt;
    }
    return path;
  }

  X509Ptr load_cert(const std::string& path, const std::string& what) {
    BioPtr bio(BIO_new_file(path.c_str(), "r"));
    X509Ptr c(bio ? PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!c) problem(what + " " + path + ": not a PEM X.509 certificate (" + openssl_error() + ")");
    return c;
  }

  void check_validity(const std::string& path, X509* c, const std::string& what) {
    std::time_t now = now_;
    if (X509_cmp_time(X509_get0_notAfter(c), &now) < 0)
      problem(what + " " + path + ": expired on " + asn1_time(X509_get0_notAfter(c)) +
              ". Fix: issue new material (scripts/make-pki DIR --force) and restart the components");
    else if (X509_cmp_time(X509_get0_notBefore(c), &now) > 0)
      problem(what + " " + path + ": not valid before " + asn1_time(X509_get0_notBefore(c)) +
              " (this host's clock says " + format_utc(now_) + "). Fix: correct the clock (NTP) or wait");
  }

  void check_issued_by(const std::string& cert_path, X509* cert, const std::string& ca_path, X509* ca) {
    StorePtr store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca);
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
    // Validity is reported on its own above; here only the signature chain matters.
    X509_VERIFY_PARAM_set_flags(X509_STORE_CTX_get0_param(ctx.get()), X509_V_FLAG_NO_CHECK_TIME);
    if (X509_verify_cert(ctx.get()) == 1) return;
    const int err = X509_STORE_CTX_get_error(ctx.get());
    problem("identity certificate " + cert_path + " ('" + name_rfc2253(X509_get_subject_name(cert)) +
            "', issuer '" + name_rfc2253(X509_get_issuer_name(cert)) + "') does not verify against the identity CA " +
            ca_path + " ('" + name_rfc2253(X509_get_subject_name(ca)) + "'): " + X509_verify_cert_error_string(err) +
            ". Fix: use the ca_cert.pem of the PKI that issued this certificate, or issue the certificate with this CA");
  }

  void check_key(const std::string& key_path, const std::string& cert_path, X509* cert) {
    BioPtr bio(BIO_new_file(key_path.c_str(), "r"));
    // A null password callback would prompt on the terminal for an encrypted key; refuse instead.
    auto no_password = [](char*, int, int, void*) { return 0; };
    KeyPtr key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, no_password, nullptr) : nullptr);
    if (!key) {
      problem("private_key " + key_path + ": not an unencrypted PEM private key (" + openssl_error() +
              "). Fix: use the <role>_key.pem written by scripts/make-pki");
      return;
    }
    if (X509_check_private_key(cert, key.get()) != 1) {
      ERR_clear_error();
      problem("private_key " + key_path + " does not match the identity certificate " + cert_path +
              ". Fix: use the key created together with that certificate (same role, same make-pki run)");
    }
  }

  // Verifies an S/MIME document was signed by the permissions CA itself (as Fast DDS does) and
  // returns its content (the XML, with the text/plain MIME header of `smime -sign -text` removed).
  std::optional<std::string> signed_content(const std::string& path, const std::string& ca_path, X509* ca) {
    BioPtr bio(BIO_new_file(path.c_str(), "r"));
    BIO* indata = nullptr;
    Pkcs7Ptr p7(bio ? SMIME_read_PKCS7(bio.get(), &indata) : nullptr);
    BioPtr in(indata);
    if (!p7) {
      problem(path + ": not an S/MIME signed document (" + openssl_error() +
              "). Fix: sign the XML with openssl smime -sign -text -signer ca_cert.pem -inkey ca_key.pem");
      return std::nullopt;
    }
    std::unique_ptr<STACK_OF(X509), CertStackDeleter> signers(sk_X509_new_null());
    sk_X509_push(signers.get(), ca);
    BioPtr out(BIO_new(BIO_s_mem()));
    if (PKCS7_verify(p7.get(), signers.get(), nullptr, in.get(), out.get(),
                     PKCS7_TEXT | PKCS7_NOVERIFY | PKCS7_NOINTERN) != 1) {
      problem(path + ": signature does not verify with the permissions CA " + ca_path + " (" + openssl_error() +
              "). Fix: sign it with that CA's key (scripts/make-pki signs governance and permissions with its CA)");
      return std::nullopt;
    }
    char* data = nullptr;
    const long n = BIO_get_mem_data(out.get(), &data);
    return std::string(data, static_cast<std::size_t>(n));
  }

  void check_governance(const std::string& path, const std::string& xml) {
    tinyxml2::XMLDocument doc;
    if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
      problem(path + ": the signed governance is not valid XML (" + std::string(doc.ErrorStr()) + ")");
      return;
    }
    const auto* rules = doc.FirstChildElement("dds") ? doc.FirstChildElement("dds")->FirstChildElement("domain_access_rules")
                                                     : nullptr;
    for (const auto* r = rules ? rules->FirstChildElement("domain_rule") : nullptr; r;
         r = r->NextSiblingElement("domain_rule"))
      if (domains_cover(r->FirstChildElement("domains"), domain_id_)) return;
    problem(path + ": no <domain_rule> covers domain " + std::to_string(domain_id_) +
            ". Fix: scripts/make-pki DIR --domains MIN-MAX with the domain inside, or change dds.domain_id");
  }

  void check_permissions(const std::string& path, const std::string& xml, const std::string& cert_path, X509* cert) {
    tinyxml2::XMLDocument doc;
    if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
      problem(path + ": the signed permissions are not valid XML (" + std::string(doc.ErrorStr()) + ")");
      return;
    }
    const std::string subject = name_rfc2253(X509_get_subject_name(cert));
    const auto want = rdn_tokens(subject);
    auto want_sorted = want;
    std::sort(want_sorted.begin(), want_sorted.end());
    const auto* perms = doc.FirstChildElement("dds") ? doc.FirstChildElement("dds")->FirstChildElement("permissions")
                                                     : nullptr;
    std::vector<std::string> subjects;
    std::string wrong_order;  // reported only if no grant matches exactly
    for (const auto* g = perms ? perms->FirstChildElement("grant") : nullptr; g; g = g->NextSiblingElement("grant")) {
      const char* sn = text_of(g, "subject_name");
      const std::string name = sn ? trim(sn) : "";
      subjects.push_back(name);
      auto tokens = rdn_tokens(name);
      if (tokens == want) {
        check_grant(path, g, name);
        return;
      }
      std::sort(tokens.begin(), tokens.end());
      if (tokens == want_sorted && wrong_order.empty())
        wrong_order = path + ": <subject_name>" + name + "</subject_name> names this certificate in the wrong order; Fast DDS "
                      "compares in RFC 2253 order (CN first) and fails with only 'initialization error'. Fix: write "
                      "<subject_name>" + subject + "</subject_name> and sign again";
    }
    if (!wrong_order.empty()) {
      problem(wrong_order);
      return;
    }
    std::string list;
    for (const auto& s : subjects) list += (list.empty() ? "'" : ", '") + s + "'";
    problem(path + ": no <grant> for this certificate's subject '" + subject + "' (" + cert_path + "); grants: " +
            (list.empty() ? "none" : list) + ". Fix: use the permissions of the same role as the certificate (<role>_permissions.smime)");
  }

  void check_grant(const std::string& path, const tinyxml2::XMLElement* g, const std::string& name) {
    const auto* validity = g->FirstChildElement("validity");
    const char* nb = text_of(validity, "not_before");
    const char* na = text_of(validity, "not_after");
    const auto t0 = nb ? parse_datetime(nb) : std::nullopt;
    const auto t1 = na ? parse_datetime(na) : std::nullopt;
    if (!t0 || !t1) {
      problem(path + ": grant '" + name + "' lacks a <validity> with not_before/not_after as YYYY-MM-DDTHH:MM:SS");
    } else if (now_ < *t0 || now_ > *t1) {
      problem(path + ": grant '" + name + "' is valid from " + nb + " to " + na + " (UTC), not now (" + format_utc(now_) +
              "); Fast DDS then finds no grant. Fix: issue new permissions (scripts/make-pki DIR --force) or correct the clock");
    }
    const char* dflt = text_of(g, "default");
    if (dflt && trim(dflt) == "ALLOW") return;
    for (const auto* r = g->FirstChildElement("allow_rule"); r; r = r->NextSiblingElement("allow_rule"))
      if (domains_cover(r->FirstChildElement("domains"), domain_id_)) return;
    problem(path + ": grant '" + name + "' has no <allow_rule> for domain " + std::to_string(domain_id_) +
            ". Fix: scripts/make-pki DIR --domains MIN-MAX with the domain inside, or change dds.domain_id");
  }

  static std::string name_rfc2253(const X509_NAME* name) {
    BioPtr bio(BIO_new(BIO_s_mem()));
    X509_NAME_print_ex(bio.get(), name, 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
    char* data = nullptr;
    const long n = BIO_get_mem_data(bio.get(), &data);
    return std::string(data, static_cast<std::size_t>(n));
  }

  const Material& m_;
  int domain_id_;
  std::time_t now_;
  std::vector<std::string> problems_;
};

}  // namespace

Material material_in(const std::string& dir, const std::string& role) {
  const auto uri = [&](const std::string& file) { return "file://" + (std::filesystem::path(dir) / file).string(); };
  Material m;
  m.identity_ca = m.permissions_ca = uri("ca_cert.pem");
  m.identity_certificate = uri(role + "_cert.pem");
  m.private_key = uri(role + "_key.pem");
  m.governance = uri("governance.smime");
  m.permissions = uri(role + "_permissions.smime");
  return m;
}

std::vector<std::string> find_problems(const Material& material, int domain_id, std::time_t now_s) {
  ERR_clear_error();
  return Checker(material, domain_id, now_s).run();
}

void check_or_throw(const Material& material, int domain_id, const std::string& context) {
  const auto problems = find_problems(material, domain_id, std::time(nullptr));
  if (problems.empty()) return;
  std::string msg = "DDS Security (" + context + "): " + std::to_string(problems.size()) + " problem" +
                    (problems.size() == 1 ? "" : "s") + " in the security material (scripts/check-pki DIR checks it too):";
  for (const auto& p : problems) msg += "\n  - " + p;
  throw params::ConfigError(msg);
}

std::string certificate_subject_rfc2253(const std::string& pem_path) {
  BioPtr bio(BIO_new_file(pem_path.c_str(), "r"));
  X509Ptr c(bio ? PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr) : nullptr);
  ERR_clear_error();
  if (!c) return "";
  BioPtr out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(c.get()), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::vector<std::string> roles_in(const std::string& dir) {
  std::vector<std::string> roles;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    const std::string suffix = "_cert.pem";
    if (f != "ca_cert.pem" && f.size() > suffix.size() &&
        f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0)
      roles.push_back(f.substr(0, f.size() - suffix.size()));
  }
  std::sort(roles.begin(), roles.end());
  return roles;
}

}  // namespace edgefly::security
