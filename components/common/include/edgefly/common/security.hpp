// Start-up checks of the DDS Security material (docs/security.md). Fast DDS 2.9 reports most
// mistakes in the certificates, keys and signed documents only as "Cannot create participant due
// to initialization error"; these checks run before the participant is created and name the file,
// what is wrong and the fix. OpenSSL (libcrypto) and tinyxml2 only, no DDS header.
#pragma once

#include <ctime>
#include <string>
#include <vector>

namespace edgefly::security {

/// The documents Fast DDS's builtin plugins read, as the URIs of the participant properties
/// (dds.sec.auth.builtin.PKI-DH.* and dds.sec.access.builtin.Access-Permissions.*).
struct Material {
  std::string identity_ca;           // PKI-DH.identity_ca
  std::string identity_certificate;  // PKI-DH.identity_certificate
  std::string private_key;           // PKI-DH.private_key
  std::string permissions_ca;        // Access-Permissions.permissions_ca
  std::string governance;            // Access-Permissions.governance
  std::string permissions;           // Access-Permissions.permissions
};

/// The material of `role` in a folder made by scripts/make-pki, as file:// URIs: ca_cert.pem (both
/// CAs), <role>_cert.pem, <role>_key.pem, governance.smime, <role>_permissions.smime.
Material material_in(const std::string& dir, const std::string& role);

/// Every problem found, one line each, naming the file, the problem and the fix (empty = none).
/// Checks: file:// URIs, readable files, certificate validity at now_s (UNIX s), identity certificate
/// signed by identity_ca, private key matches the certificate, governance and permissions signed by
/// permissions_ca, a governance rule and a permissions grant (subject in RFC 2253 order, in its
/// validity period, allowed in domain_id) for this certificate.
std::vector<std::string> find_problems(const Material& material, int domain_id, std::time_t now_s);

/// find_problems() at the current time; throws params::ConfigError listing all of them (exit 2).
/// `context` starts the message, e.g. "dds.security_dir=/etc/edgefly/pki, role mpc".
void check_or_throw(const Material& material, int domain_id, const std::string& context);

/// The subject of a PEM certificate in RFC 2253 order ("CN=mpc,O=edgefly,C=SE"); "" if unreadable.
std::string certificate_subject_rfc2253(const std::string& pem_path);

/// Roles with a <role>_cert.pem in dir, sorted (for "which identities exist" hints).
std::vector<std::string> roles_in(const std::string& dir);

}  // namespace edgefly::security
