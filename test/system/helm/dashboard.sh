#!/usr/bin/env bash
# system.helm.dashboard: the Grafana dashboard queries only metrics and labels the C++ sources
# register, in the right functions; mutated dashboards are rejected (dashboard_checks.py).
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
py=$(find_python)
timeout 120 "$py" "$HELM_TEST_DIR/dashboard_checks.py"
