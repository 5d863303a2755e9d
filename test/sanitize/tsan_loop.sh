#!/usr/bin/env bash
# The closed loop under ThreadSanitizer (scripts/run-sanitizers --tsan): the loopback launch file
# (discovery server, vehicle, MPC, relay, recorder, reference) flies a circle for 10 s with every
# edgefly process built with -fsanitize=thread, the MPC solving in the DDS receive thread
# (solve_in_receive_thread, its default). Passes when
#   - the loop really flew: the MPC said it solves in the receive thread, the relay accepted
#     commands at a closed loop's rate and stayed NOMINAL (without this, "no report" proves nothing);
#   - no process printed a ThreadSanitizer report, during the flight or at its stop. Reports go to
#     files (TSAN_REPORTS, one per process), because the launcher does not judge exit codes while it
#     stops a run; test/sanitize/tsan.supp may hide reports inside Fast DDS only (each one argued).
# Env: EDGEFLY_BIN (build-tsan/bin), TSAN_REPORTS (folder for the reports), TSAN_DURATION (10).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build-tsan/bin}"
reports="${TSAN_REPORTS:-$root/build-tsan/sanitizer-reports}"
duration="${TSAN_DURATION:-10}"
run="tsan-loop-$$"
cd "$root"
export PATH="$bin:$PATH"
rm -rf "$reports" && mkdir -p "$reports"
# history_size 4: both stacks of a race are kept for the whole flight (the default forgets the older
# one after a few seconds of DDS traffic). halt_on_error 0: collect every report of the flight.
export TSAN_OPTIONS="halt_on_error=0:history_size=4:second_deadlock_stack=1:log_path=$reports/tsan:log_exe_name=1:suppressions=$root/test/sanitize/tsan.supp:print_suppressions=0"

# The loop's binaries must be the instrumented ones (a normal build on PATH would pass trivially).
for exe in edgefly-launch edgefly-state-publisher edgefly-reference-generator edgefly-mpc edgefly-command-relay edgefly-recorder; do
  syms=$(nm "$bin/$exe" 2>/dev/null || true)  # not piped into grep -q: pipefail + SIGPIPE
  if ! grep -qw '__tsan_init' <<<"$syms"; then
    echo "tsan_loop: FAIL: $bin/$exe is missing or not built with -fsanitize=thread"
    exit 1
  fi
done
# clang 14's TSan needs the low-entropy address layout; a kernel with vm.mmap_rnd_bits > 28 breaks
# it ("unexpected memory mapping"): then fly without address randomisation (personality only, no root).
wrap=()
if ! probe=$(TSAN_OPTIONS= edgefly-mpc --version 2>&1); then
  if grep -q "unexpected memory mapping" <<<"$probe" && setarch "$(uname -m)" -R true 2>/dev/null; then
    echo "tsan_loop: this kernel's mmap randomisation breaks TSan; flying under setarch -R"
    wrap=(setarch "$(uname -m)" -R)
  else
    echo "tsan_loop: FAIL: an instrumented binary does not start: $probe"
    exit 1
  fi
fi
rm -f "$reports"/*

status=0
log="runs/$run.launch.log"
mkdir -p runs
"${wrap[@]}" timeout 180 edgefly-launch bringup/launch/loopback.launch.yaml --color never \
  --var TRAJECTORY=circle --var DURATION="$duration" --var RUN_NAME="$run" --var DS_PORT=11916 2>&1 | tee "$log" \
  || { echo "tsan_loop: FAIL: the launcher exited non-zero"; status=1; }

# 1. The loop flew, with the solve in the receive thread.
if grep -q "in the DDS receive thread" "$log"; then
  echo "  ok   the MPC solved in the DDS receive thread"
else
  echo "  FAIL the MPC never said it solves in the DDS receive thread (see $log)"; status=1
fi
# At 100 Hz a 10 s flight carries ~1000 commands; half of that is a loop that closed and kept up.
python3 test/tools/check_run.py "runs/$run" --min-commands $(( duration * 50 )) --final-state NOMINAL \
  --states-exclude FALLBACK,LAND || status=1

# 2. No ThreadSanitizer report from any process.
n=$(find "$reports" -type f | wc -l)
if [ "$n" -eq 0 ] && ! grep -q "ThreadSanitizer" "$log" runs/"$run"/logs/* 2>/dev/null; then
  echo "  ok   no ThreadSanitizer report from any process ($reports is empty)"
else
  echo "  FAIL $n ThreadSanitizer report file(s) in $reports:"
  for f in "$reports"/*; do
    [ -f "$f" ] || continue
    echo "---- $f ($(grep -c '^WARNING: ThreadSanitizer' "$f") report(s))"
    head -n 80 "$f"
  done
  grep -l "ThreadSanitizer" "$log" runs/"$run"/logs/* 2>/dev/null | sed 's/^/  also in: /' || true
  status=1
fi
exit $status
