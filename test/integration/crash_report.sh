#!/usr/bin/env bash
# A component that dies of a fatal signal writes the signal and its stack to its log (app.cpp's
# crash reporter) and still dies of that signal (exit status 128 + 11, as without the reporter).
# Control: the same component stopped by SIGINT exits 0 and writes no report.
# Exit 0 pass, 1 FAIL.
set -u
bin="${EDGEFLY_BIN:?set EDGEFLY_BIN to the build bin folder}"
work=$(mktemp -d /tmp/edgefly-crash-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# start NAME: a reference generator alone on a private domain (it waits for odometry, doing nothing)
start() {
  "$bin/edgefly-reference-generator" --config "$(dirname "$0")/../../bringup/uav1/reference_generator.yaml" \
    --domain-id 98 --set dds.discovery=simple --set dds.interfaces=127.0.0.1 --metrics-port 9697 > "$work/$1.log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do grep -q "waiting for rt/" "$work/$1.log" && return 0; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null
  fail "$1: the reference generator did not start within 10 s: $(tail -3 "$work/$1.log")"
}

start control
kill -INT "$pid"; wait "$pid"; rc=$?
[ "$rc" = 0 ] || fail "control: SIGINT should stop it cleanly, exit $rc"
grep -q "fatal signal" "$work/control.log" && fail "control: a clean stop wrote a crash report"
echo "ok: control stopped by SIGINT, exit 0, no crash report"

start crash
kill -SEGV "$pid"; wait "$pid"; rc=$?
[ "$rc" = 139 ] || fail "SIGSEGV: exit status $rc, expected 139 (killed by signal 11, as without the reporter)"
grep -q '^\*\*\* fatal signal SIGSEGV; stack' "$work/crash.log" || fail "no crash report in the log: $(tail -5 "$work/crash.log")"
frames=$(sed -n '/fatal signal SIGSEGV/,$p' "$work/crash.log" | grep -c '\[0x[0-9a-f]*\]$')
[ "$frames" -ge 3 ] || fail "the report has $frames stack frames (>= 3 expected): $(tail -8 "$work/crash.log")"
echo "ok: SIGSEGV reported with $frames stack frames, exit 139:"
sed -n '/fatal signal SIGSEGV/,$p' "$work/crash.log" | head -6
