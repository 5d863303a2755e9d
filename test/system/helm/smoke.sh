#!/usr/bin/env bash
# system.helm.smoke: renders the chart (simulation on, security off, host networking, smoke-only
# ports) and starts exactly the rendered containers under Docker - discovery servers, MPC,
# simulated robot - each with its pod spec's image, command, env, ConfigMap files and security
# context, with `docker run --network host --ipc host`. Waits for their readiness probes, then runs
# the chart's helm-test container: helm/edgefly/files/test-loop.sh records tests.durationSeconds
# and judges the last tests.window.seconds (relay NOMINAL throughout, commands accepted and
# arriving without a gap over the bound, RMS tracking error, each with its sample count) and
# scrapes the MPC's and the relay's /healthz and /metrics through their metrics Services' names
# (mapped to 127.0.0.1 with --add-host). Removes every container it made (trap), even on
# failure. Never creates Docker networks.
#   --print   only render and print the docker commands (no Docker needed)
# Env: EDGEFLY_SMOKE_PORT_BASE (default 21000: ports base+811/812 discovery, base+101..104 vehicle),
#      EDGEFLY_SMOKE_TIMEOUT (s, default 180), EDGEFLY_SMOKE_BUILD_TIMEOUT (s, default 3600),
#      EDGEFLY_SMOKE_IMAGE_REPOSITORY (default edgefly/edgefly; another repository is only for
#      checking this harness with a stand-in image, and is never built).
# shellcheck source=test/system/helm/lib.sh
source "$(dirname "$0")/lib.sh"
need helm
py=$(find_python)
print_only=0
[ "${1:-}" = "--print" ] && print_only=1

app_version=$(sed -n 's/^appVersion: *"\{0,1\}\([^"]*\)"\{0,1\}/\1/p' "$CHART/Chart.yaml")
repo=${EDGEFLY_SMOKE_IMAGE_REPOSITORY:-edgefly/edgefly}
image="$repo:$app_version"
base=${EDGEFLY_SMOKE_PORT_BASE:-21000}
budget=${EDGEFLY_SMOKE_TIMEOUT:-180}
run_id="edgefly-smoke-$$"
work=$(mktemp -d /tmp/edgefly-helm-smoke.XXXXXX)
chmod 0755 "$work"

cleanup() {
  local rc=$?
  if [ "$print_only" = 0 ] && command -v docker >/dev/null 2>&1; then
    local ids; ids=$(docker ps -aq --filter "label=edgefly.smoke=$run_id" 2>/dev/null || true)
    if [ -n "$ids" ]; then
      # shellcheck disable=SC2086
      docker rm -f $ids >/dev/null 2>&1 || true
      echo "smoke: removed $(wc -w <<<"$ids") container(s) of $run_id"
    fi
  fi
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT
trap 'echo "smoke: interrupted"; exit 130' INT TERM

if [ "$print_only" = 0 ]; then
  if ! command -v docker >/dev/null 2>&1; then
    echo "smoke: FAIL docker is not installed (scripts/setup --docker); the smoke run needs a Docker engine"; exit 1
  fi
  if ! timeout 20 docker info >/dev/null 2>&1; then
    echo "smoke: FAIL the Docker engine does not answer ('docker info' failed; start it with scripts/start-docker)"; exit 1
  fi
  if ! docker image inspect "$image" >/dev/null 2>&1; then
    [ "$repo" = edgefly/edgefly ] || { echo "smoke: FAIL stand-in image $image is missing"; exit 1; }
    builder="$REPO_ROOT/containers/build-images"
    [ -x "$builder" ] || { echo "smoke: FAIL image $image is missing and $builder does not exist to build it"; exit 1; }
    echo "smoke: image $image missing; building it with containers/build-images (timeout ${EDGEFLY_SMOKE_BUILD_TIMEOUT:-3600} s)"
    timeout "${EDGEFLY_SMOKE_BUILD_TIMEOUT:-3600}" "$builder" || { echo "smoke: FAIL containers/build-images failed"; exit 1; }
    docker image inspect "$image" >/dev/null 2>&1 || { echo "smoke: FAIL containers/build-images did not produce $image"; exit 1; }
  fi
fi

# Smoke-only values: ports away from the defaults (other tests on this machine use 11811/91xx),
# discovery reached on loopback as a robot would reach the nodes' addresses.
cat > "$work/smoke-values.yaml" <<VALUES
image:
  repository: $repo
simulation:
  enabled: true
security:
  enabled: false
discovery:
  servers:
    - port: $((base + 811))
    - port: $((base + 812))
  hostAddresses: [127.0.0.1, 127.0.0.1]
vehicles:
  uav1:
    metricsPort: $((base + 103))
    simulationPorts:
      statePublisher: $((base + 101))
      referenceGenerator: $((base + 102))
      commandRelay: $((base + 104))
VALUES
for p in $((base + 101)) $((base + 102)) $((base + 103)) $((base + 104)); do
  if [ "$print_only" = 0 ] && curl -s -m 1 -o /dev/null "http://127.0.0.1:$p/"; then
    echo "smoke: FAIL port $p already answers on this host; set EDGEFLY_SMOKE_PORT_BASE"; exit 1
  fi
done
render -f "$work/smoke-values.yaml" > "$work/rendered.yaml"
"$py" "$HELM_TEST_DIR/smoke_plan.py" "$work" < "$work/rendered.yaml" > "$work/plan.sh"

PROBES=()
started=()
start_container() {
  local name=$1; shift
  if [ "$print_only" = 1 ]; then echo "docker run -d --name $run_id-$name $*"; started+=("$name"); return 0; fi
  echo "smoke: start $name"
  docker run -d --label "edgefly.smoke=$run_id" --name "$run_id-$name" "$@" >/dev/null
  started+=("$name")
}
show_logs() {
  for n in "${started[@]}"; do echo "--- logs of $n (last 20 lines)"; docker logs --tail 20 "$run_id-$n" 2>&1 || true; done
}
# shellcheck disable=SC1091
source "$work/plan.sh"
if [ "$print_only" = 1 ]; then
  echo "docker run --rm --name $run_id-$TEST_NAME ${TEST_ARGS[*]}"
  echo "smoke: printed ${#started[@]} containers + the test container (probes: $((${#PROBES[@]} / 3)))"
  exit 0
fi
echo "smoke: ${#started[@]} containers started from the rendered pod specs; waiting for readiness"

deadline=$(( $(date +%s) + budget ))
for ((i = 0; i < ${#PROBES[@]}; i += 3)); do
  kind=${PROBES[i]} name=${PROBES[i+1]} target=${PROBES[i+2]}
  until
    if [ "$kind" = http ]; then curl -fs -m 2 -o /dev/null "$target"; else eval "docker exec $run_id-$name $target"; fi
  do
    if [ "$(docker inspect -f '{{.State.Running}}' "$run_id-$name" 2>/dev/null)" != true ]; then
      echo "smoke: FAIL $name exited (code $(docker inspect -f '{{.State.ExitCode}}' "$run_id-$name" 2>/dev/null))"; show_logs; exit 1
    fi
    if [ "$(date +%s)" -ge "$deadline" ]; then echo "smoke: FAIL $name not ready ($kind $target) within $budget s"; show_logs; exit 1; fi
    sleep 1
  done
  echo "ok   $name ready ($kind probe)"
done

left=$(( deadline - $(date +%s) ))
[ "$left" -gt 20 ] || left=20
echo "smoke: running the helm test container $TEST_NAME (timeout $left s)"
set +e
timeout "$left" docker run --label "edgefly.smoke=$run_id" --name "$run_id-$TEST_NAME" "${TEST_ARGS[@]}"
rc=$?
set -e
summary=$(find "$TEST_WORK" -name summary.json 2>/dev/null | head -n 1)
for n in "${started[@]}"; do
  if [ "$(docker inspect -f '{{.State.Running}}' "$run_id-$n" 2>/dev/null)" != true ]; then
    echo "smoke: FAIL $n stopped during the run"; rc=1
  fi
done
if [ "$rc" -ne 0 ]; then
  echo "smoke: FAIL the loop did not close (test container exit $rc)"; show_logs; exit 1
fi
echo "smoke: PASS - discovery x2, MPC and simulation from the rendered chart closed the loop${summary:+ ($summary)}"
