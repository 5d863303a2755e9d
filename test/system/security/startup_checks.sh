#!/usr/bin/env bash
# The start-up checks of the security material (components/common/src/security.cpp): each broken
# variant of a valid PKI must stop the process before DDS starts, with exit code 2 and a message
# that names the problem; the valid PKI must start (exit 0), the positive control of every case.
# Exit 0 pass, 1 FAIL, 77 SKIP (a case that cannot run here, named; the other cases still ran).
source "$(dirname "$0")/lib.sh"
pki=$(make_pki)
domain=66

# variant NAME: a copy of the valid PKI to break
variant() { rm -rf "$work/$1"; cp -r "$pki" "$work/$1"; echo "$work/$1"; }
# expect NAME CODE TEXT DIR [ARGS...]: edgefly-sec-rogue (role mpc) exits CODE and prints TEXT
# (run through RUN_AS, e.g. setpriv to another uid; empty = as this user)
RUN_AS=()
expect() {
  local name="$1" code="$2" text="$3" dir="$4"; shift 4
  local rc=0
  timeout 30 "${RUN_AS[@]}" edgefly-sec-rogue --domain-id $domain --set dds.discovery=simple --set dds.security_dir="$dir" \
    --set dds.security_role=mpc --duration 1 "$@" > "$work/$name.out" 2>&1 || rc=$?
  if [ "$rc" != "$code" ] || ! grep -qF -- "$text" "$work/$name.out"; then
    cat "$work/$name.out" >&2
    fail "$name: expected exit $code and '$text', got exit $rc"
  fi
  ok "$name: exit $rc, '$(grep -F -- "$text" "$work/$name.out" | head -1 | cut -c1-150)...'"
}

echo "startup checks:"
expect valid 0 "rogue summary" "$pki"

d=$(variant order)
sed -i 's|<subject_name>CN=mpc,O=edgefly,C=SE</subject_name>|<subject_name>C=SE, O=edgefly, CN=mpc</subject_name>|' "$d/mpc_permissions.xml"
resign "$d" mpc_permissions
expect subject_order 2 "in the wrong order" "$d"

d=$(variant other_ca_cert)
cp "$pki/other_ca/mpc_cert.pem" "$pki/other_ca/mpc_key.pem" "$d/"
expect other_ca_cert 2 "does not verify against the identity CA" "$d"

d=$(variant key_mismatch)
cp "$pki/recorder_key.pem" "$d/mpc_key.pem"
expect key_mismatch 2 "does not match the identity certificate" "$d"

d=$(variant expired)
cat > "$work/ca.cnf" <<CNF
[ca]
default_ca = edgefly
[edgefly]
database = $work/index.txt
new_certs_dir = $work
serial = $work/serial
default_md = sha256
policy = any
[any]
commonName = supplied
CNF
: > "$work/index.txt"; echo 01 > "$work/serial"
openssl req -new -key "$d/mpc_key.pem" -subj "/C=SE/O=edgefly/CN=mpc" -out "$work/mpc.csr"
openssl ca -config "$work/ca.cnf" -batch -notext -preserveDN -cert "$d/ca_cert.pem" -keyfile "$d/private/ca_key.pem" \
  -startdate 20200101000000Z -enddate 20200102000000Z -in "$work/mpc.csr" -out "$d/mpc_cert.pem" 2>/dev/null
expect expired_cert 2 "expired on" "$d"

d=$(variant unsigned)
cp "$pki/other_ca/mpc_permissions.smime" "$d/mpc_permissions.smime"
expect permissions_other_signer 2 "signature does not verify with the permissions CA" "$d"

expect missing_role 2 "identities in" "$pki" --set dds.security_role=nobody

# Material this process cannot read, as in a container that runs as uid 10001 on a PKI made without
# --owner: the start-up check names the uid and the fix. As root (which reads any file) the check
# runs as uid 10001 through setpriv; otherwise the key is made unreadable to this user (mode 000).
not_run=""
d=$(variant unreadable)
if [ "$(id -u)" -ne 0 ]; then
  chmod 000 "$d/mpc_key.pem"
  expect unreadable_key 2 "exists but this process (uid $(id -u)) cannot read it" "$d"
elif command -v setpriv > /dev/null; then
  chmod o+x "$work"
  RUN_AS=(setpriv --reuid=10001 --regid=10001 --clear-groups)
  expect unreadable_key 2 "exists but this process (uid 10001) cannot read it" "$d"
  RUN_AS=()
else
  not_run="unreadable_key: running as root without setpriv (util-linux), so no file is unreadable to this process"
fi

# A non-file:// URI from an XML profile (security properties in FASTRTPS_DEFAULT_PROFILES_FILE).
cat > "$work/profile.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="secure" is_default_profile="true">
    <rtps>
      <propertiesPolicy>
        <properties>
          <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name><value>file:$pki/ca_cert.pem</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name><value>file://$pki/mpc_cert.pem</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name><value>file://$pki/mpc_key.pem</value></property>
          <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name><value>file://$pki/ca_cert.pem</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.governance</name><value>file://$pki/governance.smime</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name><value>file://$pki/mpc_permissions.smime</value></property>
          <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
        </properties>
      </propertiesPolicy>
    </rtps>
  </participant>
</profiles>
XML
FASTRTPS_DEFAULT_PROFILES_FILE="$work/profile.xml" expect non_file_uri 2 "is not a file:// URI" none
[ -z "$not_run" ] || skip "$not_run (every other case passed)"
echo "startup_checks: all passed"
