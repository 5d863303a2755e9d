#!/usr/bin/env bash
# system.helm.schema: every bad-values/*.yaml must be rejected by `helm template` (schema or the
# chart's cross-key checks) with the message named on its first line ("# expect: REGEX").
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
need helm
fails=0 n=0
for f in "$HELM_TEST_DIR"/bad-values/*.yaml; do
  n=$((n + 1))
  name=$(basename "$f")
  expect=$(sed -n '1s/^# expect: //p' "$f")
  [ -n "$expect" ] || { echo "FAIL $name: first line must be '# expect: REGEX'"; fails=$((fails + 1)); continue; }
  if out=$(render -f "$f" 2>&1); then
    echo "FAIL $name: accepted, expected rejection matching: $expect"; fails=$((fails + 1))
  elif grep -Eq -- "$expect" <<<"$out"; then
    echo "ok   $name rejected: $(grep -E -m1 -o -- "$expect" <<<"$out")"
  else
    echo "FAIL $name: rejected, but without /$expect/:"; echo "$out" | head -5; fails=$((fails + 1))
  fi
done
[ "$n" -gt 0 ] || { echo "FAIL: no bad-values files"; exit 1; }
# The defaults themselves must pass, or the rejections above prove nothing.
render >/dev/null || { echo "FAIL: the chart's default values are rejected"; exit 1; }
echo "ok   default values accepted"
if [ "$fails" -ne 0 ]; then echo "schema: $fails of $n bad-values files not rejected as expected"; exit 1; fi
echo "schema: all $n bad-values files rejected with the expected message"
