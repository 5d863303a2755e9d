#!/usr/bin/env bash
# system.helm.lint: `helm lint --strict` and `helm template` for the chart's defaults and every
# ci/*-values.yaml scenario; also checks the scenario set is complete and the image is pinned.
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
need helm
fails=0
check() { if "$@"; then :; else echo "FAIL: $*"; fails=$((fails + 1)); fi; }

scenarios=(default no-hostnetwork multi-vehicle hot-standby security-off simulation discovery-server observability)
for s in "${scenarios[@]}"; do
  [ -f "$CHART/ci/$s-values.yaml" ] || { echo "FAIL: missing scenario ci/$s-values.yaml"; fails=$((fails + 1)); }
done

lint_one() {  # $1 = label, rest = helm args
  local label=$1; shift
  local out
  if out=$(timeout 60 helm lint --strict "$CHART" "$@" 2>&1); then
    echo "ok   helm lint --strict ($label)"
  else
    echo "FAIL helm lint --strict ($label):"; echo "$out"; return 1
  fi
  if out=$(render "$@" 2>&1); then
    local n; n=$(grep -c '^kind:' <<<"$out" || true)
    echo "ok   helm template ($label): $n objects"
    if grep -q 'image: .*:latest' <<<"$out"; then echo "FAIL ($label): an image uses :latest"; return 1; fi
    local want; want="image: edgefly/edgefly:$(sed -n 's/^appVersion: *"\{0,1\}\([^"]*\)"\{0,1\}/\1/p' "$CHART/Chart.yaml")"
    grep -q "$want" <<<"$out" || { echo "FAIL ($label): no '$want' (image tag must default to appVersion)"; return 1; }
  else
    echo "FAIL helm template ($label):"; echo "$out"; return 1
  fi
}

check lint_one "chart values"
for f in "$CHART"/ci/*-values.yaml; do
  check lint_one "ci/$(basename "$f")" -f "$f"
done
if [ "$fails" -ne 0 ]; then echo "lint: $fails check(s) failed"; exit 1; fi
echo "lint: all checks passed"
