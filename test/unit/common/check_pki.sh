#!/usr/bin/env bash
# unit.common.check_pki: scripts/check-pki (a thin call of edgefly-check-pki, the components' own
# security checks) on a PKI made here by scripts/make-pki: a good folder passes (exit 0, "OK"), the
# same folder with one role's key swapped for another's fails that role (exit 1, the problem named),
# a grant that runs out within --days fails "within N days", and usage errors exit 2.
# Usage: check_pki.sh SOURCE_DIR BIN_DIR
set -uo pipefail
src=$1 bin=$2
tmp=$(mktemp -d /tmp/edgefly-check-pki.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fails=0
expect() {  # NAME WANT_RC REGEX -- COMMAND...
  local name=$1 want=$2 re=$3 out rc
  shift 4
  out=$("$@" 2>&1); rc=$?
  if [ "$rc" = "$want" ] && grep -Eq -- "$re" <<<"$out"; then echo "ok   $name (exit $rc)"
  else echo "FAIL $name: exit $rc (want $want), output without /$re/:"; sed 's/^/       /' <<<"$out"; fails=$((fails + 1)); fi
}
"$src/scripts/make-pki" "$tmp/pki" --days 3 --domains 0-10 > "$tmp/make-pki.log" 2>&1 || { cat "$tmp/make-pki.log"; exit 1; }
export BUILD_DIR=${bin%/bin}
check="$src/scripts/check-pki"
expect "good PKI, every role" 0 "check-pki: $tmp/pki OK \([0-9]+ roles\)" -- "$check" "$tmp/pki" --days 1
expect "good PKI, one role" 0 "OK \(1 roles\)" -- "$check" "$tmp/pki" mpc --days 1
expect "grant ends within --days" 1 "FAIL within 5 days \\(checked as of .* UTC\\): .*mpc_permissions.smime: grant" -- "$check" "$tmp/pki" mpc --days 5
expect "domain outside the grants" 1 "no <allow_rule> for domain 20|no <domain_rule> covers domain 20" -- "$check" "$tmp/pki" mpc --days 1 --domain 20
cp -r "$tmp/pki" "$tmp/bad"
cp "$tmp/bad/command_relay_key.pem" "$tmp/bad/mpc_key.pem"
expect "mpc's key swapped for the relay's" 1 "mpc_key.pem does not match the identity certificate" -- "$check" "$tmp/bad" mpc --days 1
expect "... and the other roles still pass" 0 "OK \(1 roles\)" -- "$check" "$tmp/bad" command_relay --days 1
expect "unknown role" 1 "cannot read .*nobody_cert.pem" -- "$check" "$tmp/pki" nobody --days 1
expect "no DIR" 2 "DIR is required" -- "$check"
expect "unknown option" 2 "argument was not expected: --bogus" -- "$check" "$tmp/pki" --bogus
expect "--days without a number" 2 "--days: Value x " -- "$check" "$tmp/pki" --days x
[ "$fails" = 0 ] && echo "check_pki: all cases as expected" || { echo "check_pki: $fails case(s) wrong"; exit 1; }
