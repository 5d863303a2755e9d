#!/usr/bin/env bash
# system.helm.test_loop: the helm test's judge (helm/edgefly/files/test-loop.sh) on fabricated
# run folders - a clean flight passes, each defect in the window fails its one check - and its
# live mode against HTTP endpoints on 127.0.0.1 (test_loop_checks.py).
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
py=$(find_python)
timeout 300 "$py" "$HELM_TEST_DIR/test_loop_checks.py"
