#!/usr/bin/env bash
# system.helm.k8s_validator: unit checks of the strict Kubernetes validator
# (test/ecosystem/k8s-schema.mjs): good objects pass, each kind of defect is caught with its path.
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
need_ecosystem
cd "$REPO_ROOT/test/ecosystem" && timeout 120 node k8s-validate-selftest.mjs
