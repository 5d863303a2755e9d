# shellcheck shell=bash
# Shared by the Helm system tests (sourced): paths, tool checks, a bounded `helm template`.
# Every test prints what it checked and exits non-zero on the first failed check.
set -euo pipefail
HELM_TEST_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO_ROOT=$(cd "$HELM_TEST_DIR/../../.." && pwd)
CHART="$REPO_ROOT/helm/edgefly"
RELEASE=edgefly

need() {
  command -v "$1" >/dev/null 2>&1 || { echo "$(basename "$0"): $1 not found (install with scripts/setup --helm)" >&2; exit 1; }
}

# Renders the chart (release "edgefly", namespace "edgefly") with extra helm arguments; bounded.
render() {
  timeout 60 helm template "$RELEASE" "$CHART" --namespace edgefly "$@"
}

# The python used to parse rendered YAML: must have PyYAML.
find_python() {
  for p in python3 /usr/bin/python3; do
    if command -v "$p" >/dev/null 2>&1 && "$p" -c "import yaml" 2>/dev/null; then echo "$p"; return 0; fi
  done
  echo "$(basename "$0"): no python3 with PyYAML (apt-get install python3-yaml)" >&2
  exit 1
}

# The npm packages of test/ecosystem (kubernetes-models and the rest), installed by
# `scripts/setup --helm` (npm ci). Missing: the test cannot run its case (ctest skip code 77).
need_ecosystem() {
  need node
  local dir="$REPO_ROOT/test/ecosystem/node_modules"
  for p in kubernetes-models @kubernetes-models/prometheus-operator; do
    [ -f "$dir/$p/package.json" ] || {
      echo "$(basename "$0"): SKIP npm package $p missing under test/ecosystem (install with scripts/setup --helm, or: cd test/ecosystem && npm ci)"
      exit 77
    }
  done
}
