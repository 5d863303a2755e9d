#!/usr/bin/env bash
# Builds the libFuzzer targets in their own clang configure (build-fuzz/: clang++,
# -fsanitize=address,fuzzer-no-link on every library, -fsanitize=fuzzer,address on the targets) and
# runs each for a bounded time from the seed corpus in test/fuzz/corpus/. Fails on any crash, leak,
# sanitizer report or timeout; the reproducer is left in build-fuzz/fuzz/artifacts-<target>/ (keep
# it in test/fuzz/regressions/<target>/ once fixed: those inputs are replayed first on every run).
#   FUZZ_SECONDS=20 (per target)  FUZZ_BUILD=<root>/build-fuzz  FUZZ_JOBS=2  FUZZ_TARGETS="a b c"
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="${FUZZ_BUILD:-$root/build-fuzz}"
secs="${FUZZ_SECONDS:-20}"
jobs="${FUZZ_JOBS:-2}"
targets="${FUZZ_TARGETS:-config_loader urdf_loader relay_commands}"
command -v clang++ >/dev/null || { echo "run_fuzzers: clang++ not found (apt-get install clang)"; exit 2; }

if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DEDGEFLY_BUILD_FUZZERS=ON -DEDGEFLY_BUILD_BENCHMARKS=OFF -DEDGEFLY_BUILD_TESTS=ON \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,fuzzer-no-link -fno-omit-frame-pointer" >"$build.configure.log" 2>&1 \
    || { tail -30 "$build.configure.log"; echo "run_fuzzers: configure failed (log: $build.configure.log)"; exit 1; }
fi
names=()
for t in $targets; do names+=("edgefly_fuzz_$t"); done
known=$(cmake --build "$build" --target help)   # not piped into grep -q: pipefail + SIGPIPE
if ! grep -q "edgefly_fuzz_" <<<"$known"; then
  echo "run_fuzzers: no fuzz targets in $build: test/fuzz is not added to the build yet"
  echo "  (test/CMakeLists.txt: add 'fuzz' to the foreach(dir IN ITEMS unit integration system) list)"
  exit 1
fi
cmake --build "$build" --target "${names[@]}" -j "$jobs"

status=0
printf '\n%-16s %10s %10s %8s %s\n' target seconds execs corpus result
for t in $targets; do
  exe="$build/fuzz/edgefly_fuzz_$t"
  work="$build/fuzz/corpus-$t"        # grows across runs; the seeds in the source tree stay untouched
  art="$build/fuzz/artifacts-$t/"
  mkdir -p "$work" "$art"
  log="$build/fuzz/$t.log"
  set +e
  # Inputs that once crashed (test/fuzz/regressions/<target>/) are replayed first, every run.
  reg=("$root/test/fuzz/regressions/$t"/*)
  if [ -e "${reg[0]}" ] && ! "$exe" -timeout=10 -artifact_prefix="$art" "${reg[@]}" >"$log.regressions" 2>&1; then
    printf '%-16s %10s %10s %8s %s\n' "$t" - - - "FAIL: a regression input crashes again (see $log.regressions)"
    grep -m3 -E "what\(\)|ERROR|SUMMARY" "$log.regressions" | sed 's/^/    /'
    status=1
  fi
  "$exe" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$art" \
    "$work" "$root/test/fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  size=$(ls "$work" | wc -l)
  if [ $rc -eq 0 ]; then result=ok; else result="FAIL (exit $rc, see $log)"; status=1; fi
  printf '%-16s %10s %10s %8s %s\n' "$t" "$secs" "${execs:-?}" "$size" "$result"
  if [ $rc -ne 0 ]; then grep -m5 -E "ERROR|SUMMARY|deadly|Test unit written" "$log" | sed 's/^/    /'; fi
done
exit $status
