# Shared helpers of the DDS Security tests (sourced). Every test makes its own PKI in a temp dir,
# uses simple discovery on its own domain id and its own metrics ports, and is bounded by timeouts.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
export PATH="$bin:$PATH"
unset ROS_DISCOVERY_SERVER EDGEFLY_SECURITY_DIR FASTRTPS_DEFAULT_PROFILES_FILE
cd "$root"
work=$(mktemp -d /tmp/edgefly-sec-XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "  ok   $*"; }
# skip REASON: ctest's skip code (SKIP_RETURN_CODE 77): the case was not tested, which is not a pass.
skip() { echo "SKIP: $*" >&2; exit 77; }

# make_pki [NAME]: a fresh PKI (scripts/make-pki) in $work/NAME (default pki); prints its path.
make_pki() { "$root/scripts/make-pki" "$work/${1:-pki}" --days 2 >/dev/null; echo "$work/${1:-pki}"; }
# resign DIR DOC: sign DIR/DOC.xml again with DIR's CA into DIR/DOC.smime (as make-pki does).
resign() { openssl smime -sign -text -in "$1/$2.xml" -out "$1/$2.smime" -signer "$1/ca_cert.pem" -inkey "$1/private/ca_key.pem"; }
# grant_publish DIR ROLE TOPIC: adds TOPIC to ROLE's publish grant in DIR and signs it again.
grant_publish() {
  sed -i "/<publish>/,/<\/topics>/ s|</topics>|  <topic>$3</topic>\n          </topics>|" "$1/$2_permissions.xml"
  grep -qF "<topic>$3</topic>" "$1/$2_permissions.xml" || fail "grant_publish: $3 not added to $1/$2_permissions.xml"
  resign "$1" "$2_permissions"
}

# secure_flight RUN_NAME DURATION VAR=VALUE...: the circle through secure.launch.yaml (bounded).
secure_flight() {
  local run="$1" duration="$2"; shift 2
  local vars=()
  for v in "$@"; do vars+=(--var "$v"); done
  timeout $((duration + 90)) edgefly-launch test/system/security/secure.launch.yaml --color never \
    --var RUN_NAME="$run" --var DURATION="$duration" "${vars[@]}" > "$work/$run.launch.log" 2>&1 ||
    { tail -30 "$work/$run.launch.log" >&2; fail "launch of $run failed (log: runs/$run/logs)"; }
}

# flight_pids PID: every process below PID (a backgrounded secure_flight: launch and components).
flight_pids() { local c; for c in $(ps -o pid= --ppid "$1" 2>/dev/null); do echo "$c"; flight_pids "$c"; done; }

# shm_snapshot OUT TAG PID...: copies every /dev/shm file the processes have mapped (Fast DDS's
# shared-memory segments and ports) into OUT/NAME.TAG, while they run; prints the number copied.
shm_snapshot() {
  local out="$1" tag="$2" f n=0; shift 2
  mkdir -p "$out"
  for f in $(for p in "$@"; do awk '$6 ~ /^\/dev\/shm\// { print $6 }' "/proc/$p/maps" 2>/dev/null; done | sort -u); do
    cat "$f" > "$out/${f##*/}.$tag" 2>/dev/null && n=$((n + 1))
  done
  echo "$n"
}
# occurrences NEEDLE FILE...: how often NEEDLE occurs in the files (bytes, not lines; 0 is an answer)
occurrences() {
  local n="$1" f; shift
  for f in "$@"; do [ -f "$f" ] || fail "occurrences: no file $f"; done
  cat "$@" | { grep -a -o -F -- "$n" || true; } | wc -l
}

# summary_field LINE KEY: the value of KEY in a tool's "... summary: k=v k=v" line (empty if absent)
summary_field() { tr ' ' '\n' <<< "$1" | sed -n "s/^$2=//p"; }

# json RUN EXPR: a value of runs/RUN/summary.json, e.g. json r1 's["timing"]["rtt_ms"]["median"]'
json() { python3 -c "import json,sys; s=json.load(open('runs/$1/summary.json')); print($2)"; }

# metric URL NAME: sum of a Prometheus metric's samples (0 if absent)
metric() {
  curl -fsS "$1" 2>/dev/null | awk -v n="$2" '$1 == n || index($1, n "{") == 1 { s += $NF } END { print s + 0 }'
}

# wait_http URL TIMEOUT_S
wait_http() {
  local deadline=$((SECONDS + $2))
  until curl -fsS -o /dev/null "$1" 2>/dev/null; do
    [ $SECONDS -lt $deadline ] || fail "$1 not up within $2 s"
    sleep 0.2
  done
}
