#!/usr/bin/env bash
# system.helm.render: object-level assertions on the rendered chart (render_checks.py).
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
need helm
py=$(find_python)
timeout 300 "$py" "$HELM_TEST_DIR/render_checks.py"
