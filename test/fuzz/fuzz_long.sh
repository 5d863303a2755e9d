#!/usr/bin/env bash
# Open-ended fuzzing, for long runs by hand (never in CI: its result depends on luck and time; CI runs
# the deterministic run_fuzzers.sh). Builds the fuzz targets in build-san/ (scripts/run-sanitizers'
# tree: clang, ASan + UBSan + libFuzzer), then fuzzes each target for --seconds with a random seed and
# a corpus that grows across runs in <build>/fuzz/corpus-<target>/ (seeded from the committed corpus
# and the regression inputs, never written back to the source tree). Crashers, leaks and timeouts go
# to --out/<target>/; the script names each one and exits 1 if any was found.
#   fuzz_long.sh [--seconds 600] [--out runs/fuzz-long-<date>] [--build build-san] [--jobs 1] [TARGET...]
# A finding, once fixed: copy its file to test/fuzz/regressions/<target>/ (CI then runs it every time).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
secs=600 out="$root/runs/fuzz-long-$(date +%Y%m%d-%H%M%S)" build="${SAN_BUILD:-$root/build-san}" jobs=1 targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) secs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    -*) echo "fuzz_long: unknown option '$1'" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(config_loader urdf_loader relay_commands)
case "$secs" in ''|*[!0-9]*) echo "fuzz_long: --seconds '$secs' is not a whole number of seconds" >&2; exit 2 ;; esac

# The CI script's tree and flags: build only.
SAN_BUILD="$build" "$root/scripts/run-sanitizers" --fuzz --build-only >/dev/null \
  || { echo "fuzz_long: building the fuzz targets failed: run scripts/run-sanitizers --fuzz --build-only"; exit 1; }
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/test/sanitize/lsan.supp:print_suppressions=0"
[ -x /usr/lib/llvm-14/bin/llvm-symbolizer ] && export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer

found=0
printf '%-16s %8s %10s %8s  %s\n' target seconds execs corpus result
for t in "${targets[@]}"; do
  exe="$build/fuzz/edgefly_fuzz_$t"
  corpus="$build/fuzz/corpus-$t"
  art="$out/$t/"
  mkdir -p "$corpus" "$art"
  log="$out/$t.log"
  rc=0
  # -jobs N runs N fuzzing processes (each with its own log, fuzz-<n>.log in the current folder).
  extra=()
  [ "$jobs" -gt 1 ] && extra=(-jobs="$jobs" -workers="$jobs")
  (cd "$out" && "$exe" -max_total_time="$secs" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$art" "${extra[@]}" "$corpus" "$here/corpus/$t" "$here/regressions/$t" >"$log" 2>&1) || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  n=$(find "$art" -type f | wc -l)
  if [ "$n" -gt 0 ] || [ $rc -ne 0 ]; then
    found=1
    printf '%-16s %8s %10s %8s  %s\n' "$t" "$secs" "${execs:-?}" "$(ls "$corpus" | wc -l)" "FOUND $n (exit $rc, log $log)"
    find "$art" -type f | sed 's/^/    new crasher: /'
    grep -m5 -E "ERROR|SUMMARY|deadly" "$log" | sed 's/^/    /' || true
  else
    printf '%-16s %8s %10s %8s  %s\n' "$t" "$secs" "${execs:-?}" "$(ls "$corpus" | wc -l)" ok
  fi
done
if [ $found -eq 1 ]; then
  echo "fuzz_long: new crashers written to $out/<target>/ (replay: $build/fuzz/edgefly_fuzz_<target> FILE)"
  exit 1
fi
echo "fuzz_long: nothing found in ${secs} s per target (corpus kept in $build/fuzz/corpus-<target>/, logs in $out/)"
