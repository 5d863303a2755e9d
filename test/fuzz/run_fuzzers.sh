#!/usr/bin/env bash
# The deterministic fuzz run of CI (ctest -L fuzz in build-san/, from scripts/run-sanitizers --fuzz):
# each target starts from the committed seeds (corpus/<target>/) and the regression inputs
# (regressions/<target>/), in sorted order, with a fixed -seed and a fixed number of -runs. Same
# binary, same inputs: the same executions, so a red run means the code changed, not a lucky mutation.
# Nothing is written into the source tree: new corpus units go to a temporary folder, removed at the
# end; a crasher is written to <build>/fuzz/artifacts-<target>/ and named.
#   run_fuzzers.sh [--build DIR] [--seed N] [--runs N] TARGET...    (TARGET: config_loader, ...)
# Open-ended fuzzing with a growing corpus, for long runs by hand: fuzz_long.sh.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build="$root/build-san" seed=18 runs=10000 targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    -*) echo "run_fuzzers: unknown option '$1'" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
build=$(cd "$build" && pwd)   # absolute: the fuzzer runs from a temporary folder
[ ${#targets[@]} -gt 0 ] || { echo "run_fuzzers: name at least one target (config_loader urdf_loader relay_commands)" >&2; exit 2; }

# Fixed -seed alone is not enough: addresses reach libFuzzer's feedback (comparison tracing of pointers,
# containers ordered or hashed by address), so with address randomisation two runs of the same seed
# took different mutations (relay_commands, 5000 runs: cov 512 vs 367). setarch -R turns randomisation
# off for this process only (a personality flag, no root). -reload=0: libFuzzer re-reads its corpus folder
# every second by default, a clock-driven step that shifted one execution (relay_commands, at about
# execution 11 500) and from there the whole run. With these and the fixed names and environment below,
# two 30 000-run runs from different folders and environments logged identically.
norand=()
if setarch "$(uname -m)" -R true 2>/dev/null; then
  norand=(setarch "$(uname -m)" -R)
else
  echo "run_fuzzers: WARNING: setarch -R is refused here: with address randomisation the runs are not repeatable" >&2
fi

status=0
printf '%-16s %6s %8s %9s %6s %6s %6s  %s\n' target seed runs seconds cov ft corpus result
for t in "${targets[@]}"; do
  exe="$build/fuzz/edgefly_fuzz_$t"
  [ -x "$exe" ] || { echo "run_fuzzers: $exe not built (scripts/run-sanitizers --fuzz builds it)" >&2; exit 2; }
  seeds=()
  while IFS= read -r -d '' f; do seeds+=("$f"); done < <(find "$here/corpus/$t" "$here/regressions/$t" -type f -print0 2>/dev/null | LC_ALL=C sort -z)
  [ ${#seeds[@]} -gt 0 ] || { echo "run_fuzzers: no seed inputs in $here/corpus/$t" >&2; exit 2; }
  work=$(mktemp -d "${TMPDIR:-/tmp}/edgefly-fuzz-$t.XXXXXX")
  art="$build/fuzz/artifacts-$t/"
  mkdir -p "$art" "$work/seeds" "$work/corpus" "$work/artifacts"
  log="$build/fuzz/$t.log"
  # -seed_inputs (not a corpus folder): libFuzzer reads a folder in readdir order, which differs
  # between file systems and machines; the list keeps the order. The fuzzer runs in $work with short
  # fixed names (./fuzz, seeds/0000, ...) and a fixed, minimal environment: even without address
  # randomisation the stack's addresses move with the size of argv and the environment, and stack
  # addresses reach libFuzzer's comparison dictionary (relay_commands: the same seed from ctest and
  # from a shell diverged at execution 1559 on a dictionary word that differed in one address byte).
  # -timeout is per input and generous (a loaded machine must not turn a slow input into a finding).
  list="" n=0
  for f in "${seeds[@]}"; do
    name=$(printf 'seeds/%04d' "$n"); cp "$f" "$work/$name"; list+="${list:+,}$name"; n=$((n + 1))
  done
  ln -s "$exe" "$work/fuzz"
  cp "$here/../sanitize/lsan.supp" "$work/lsan.supp"
  fixed_env=(ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
             LSAN_OPTIONS=suppressions=lsan.supp:print_suppressions=0)
  [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ] && fixed_env+=(ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer)
  t0=$(date +%s%N)
  rc=0
  (cd "$work" && exec env -i "${fixed_env[@]}" "${norand[@]}" ./fuzz -seed="$seed" -runs="$runs" -timeout=30 \
    -rss_limit_mb=2048 -reload=0 -print_final_stats=1 -artifact_prefix=artifacts/ -seed_inputs="$list" corpus) \
    >"$log" 2>&1 || rc=$?
  for f in "$work"/artifacts/*; do [ -f "$f" ] && cp "$f" "$art" && echo "run_fuzzers: $t: crasher kept as $art$(basename "$f")"; done
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  secs="$((ms / 1000)).$(( ms % 1000 / 100 ))"
  last=$(grep -E '^#[0-9]+.*(DONE|cov:)' "$log" | tail -1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$last")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  size=$(find "$work/corpus" -type f | wc -l)
  rm -rf "$work"
  if [ $rc -eq 0 ] && [ "${execs:-0}" -ge "$runs" ]; then
    result=ok
  elif [ $rc -eq 0 ]; then
    result="FAIL: ${execs:-no} executions of $runs (see $log)"; status=1
  else
    result="FAIL (exit $rc; log $log)"; status=1
  fi
  printf '%-16s %6s %8s %9s %6s %6s %6s  %s\n' "$t" "$seed" "${execs:-?}" "$secs" "${cov:-?}" "${ft:-?}" "$size" "$result"
  if [ $rc -ne 0 ]; then
    grep -m8 -E "ERROR|SUMMARY|deadly|==[0-9]+==|Test unit written|what\(\)" "$log" | sed 's/^/    /' || true
    echo "    reproduce: $exe <the file named above>; keep it in test/fuzz/regressions/$t/ once fixed"
  fi
done
exit $status
