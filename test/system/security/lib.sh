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

make_pki() { "$root/scripts/make-pki" "$work/pki" --days 2 >/dev/null; echo "$work/pki"; }

# secure_flight RUN_NAME DURATION VAR=VALUE...: the circle through secure.launch.yaml (bounded).
secure_flight() {
  local run="$1" duration="$2"; shift 2
  local vars=()
  for v in "$@"; do vars+=(--var "$v"); done
  timeout $((duration + 90)) edgefly-launch test/system/security/secure.launch.yaml --color never \
    --var RUN_NAME="$run" --var DURATION="$duration" "${vars[@]}" > "$work/$run.launch.log" 2>&1 ||
    { tail -30 "$work/$run.launch.log" >&2; fail "launch of $run failed (log: runs/$run/logs)"; }
}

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
