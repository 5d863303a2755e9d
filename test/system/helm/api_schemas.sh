#!/usr/bin/env bash
# system.helm.api_schemas: every rendered variant of the chart against the Kubernetes API's
# OpenAPI schemas (kubernetes-models, Kubernetes 1.36.0), strictly: unknown fields are errors.
# Permanent negative cases in the same run (api_schemas.py).
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
need helm
need_ecosystem
py=$(find_python)
timeout 600 "$py" "$HELM_TEST_DIR/api_schemas.py"
