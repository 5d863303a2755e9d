# shellcheck shell=bash
# Shared by the docker compose system tests (sourced): engine + image set-up, an isolated compose
# project (own project name, DDS domain, ports and run folder, so parallel runs and other
# engineers' processes on this host do not meet), health waits, cleanup of every container the
# project made (trap, also on failure), and summary.json reading. Never creates Docker networks:
# every service uses host networking.
# Env: EDGEFLY_DOCKER_SKIP_BUILD=1 (use the existing image, do not run containers/build-images),
#      EDGEFLY_DOCKER_BUILD_TIMEOUT (s, default 3600), EDGEFLY_DOCKER_RUNS (parent of run folders,
#      default /tmp), EDGEFLY_IMAGE (a stand-in image, only to check this harness; never built).
set -euo pipefail
DOCKER_TEST_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO_ROOT=$(cd "$DOCKER_TEST_DIR/../../.." && pwd)
COMPOSE_FILE="$REPO_ROOT/containers/compose.yaml"
ENV_FILE="$REPO_ROOT/containers/edgefly.env"
TEST_NAME=$(basename "$0" .sh)
T_START=$(date +%s)

log() { echo "$TEST_NAME: [$(( $(date +%s) - T_START )) s] $*"; }
fail() { echo "$TEST_NAME: FAIL $*"; exit 1; }
elapsed() { echo $(( $(date +%s) - T_START )); }

# docker-compose 1.29 (Debian) or the v2 plugin, whichever exists.
if command -v docker-compose >/dev/null 2>&1; then COMPOSE_BIN=(docker-compose)
elif docker compose version >/dev/null 2>&1; then COMPOSE_BIN=(docker compose)
else echo "$TEST_NAME: FAIL neither docker-compose nor 'docker compose' found (scripts/setup --docker)"; exit 1; fi

# The image tag: the value compose uses (edgefly.env), which must be CMakeLists' version.
image_from_env() { sed -n 's/^EDGEFLY_IMAGE=//p' "$ENV_FILE"; }

ensure_engine_and_image() {
  command -v docker >/dev/null 2>&1 || fail "docker is not installed (scripts/setup --docker)"
  timeout 60 "$REPO_ROOT/scripts/start-docker" >/dev/null || fail "no Docker engine (scripts/start-docker failed)"
  local image; image=$(image_from_env)
  local version; version=$(sed -n 's/^project(edgefly VERSION \([0-9][0-9.]*\).*/\1/p' "$REPO_ROOT/CMakeLists.txt")
  [ "$image" = "edgefly/edgefly:$version" ] || fail "containers/edgefly.env has EDGEFLY_IMAGE=$image but CMakeLists.txt's version is $version"
  # A stand-in image (only for checking this harness) is never built.
  if [ -n "${EDGEFLY_IMAGE:-}" ] && [ "$EDGEFLY_IMAGE" != "$image" ]; then
    docker image inspect "$EDGEFLY_IMAGE" >/dev/null 2>&1 || fail "stand-in image $EDGEFLY_IMAGE is missing"
    log "using the stand-in image $EDGEFLY_IMAGE (EDGEFLY_IMAGE)"
    return 0
  fi
  if [ "${EDGEFLY_DOCKER_SKIP_BUILD:-0}" = 1 ] && docker image inspect "$image" >/dev/null 2>&1; then
    log "using the existing image $image (EDGEFLY_DOCKER_SKIP_BUILD=1)"
  else
    local t0; t0=$(date +%s)
    log "building $image (containers/build-images; layers cached when the sources did not change)"
    timeout "${EDGEFLY_DOCKER_BUILD_TIMEOUT:-3600}" "$REPO_ROOT/containers/build-images" > "$WORK/build.log" 2>&1 \
      || { tail -n 30 "$WORK/build.log"; fail "containers/build-images failed (log above)"; }
    log "image ready in $(( $(date +%s) - t0 )) s ($(tail -n 1 "$WORK/build.log"))"
  fi
}

# setup_project PORT_BASE DOMAIN_ID: an isolated project; exports the compose variables.
setup_project() {
  local base=$1
  PROJECT="edgefly-${TEST_NAME//_/-}-$$"
  WORK=$(mktemp -d "${EDGEFLY_DOCKER_RUNS:-/tmp}/edgefly-$TEST_NAME.XXXXXX")
  # Written by the containers' uid 10001.
  chmod 0777 "$WORK"
  mkdir -p "$WORK/runs" && chmod 0777 "$WORK/runs"
  export EDGEFLY_DOMAIN_ID=$2
  export EDGEFLY_DISCOVERY_PORT=$((base + 811))
  export ROS_DISCOVERY_SERVER="127.0.0.1:$EDGEFLY_DISCOVERY_PORT"
  export EDGEFLY_STATE_PUBLISHER_PORT=$((base + 101)) EDGEFLY_REFERENCE_PORT=$((base + 102))
  export EDGEFLY_MPC_PORT=$((base + 103)) EDGEFLY_RELAY_PORT=$((base + 104)) EDGEFLY_RECORDER_PORT=$((base + 105))
  export EDGEFLY_MPC_STANDBY_PORT=$((base + 106)) EDGEFLY_FLEET_MPC_PORT=$((base + 107)) EDGEFLY_FLEET_SIM_PORT=$((base + 108))
  export EDGEFLY_RUNS_DIR="$WORK/runs" EDGEFLY_BRINGUP_DIR="$REPO_ROOT/bringup"
  # The transport: the env file's unless the caller exported one.
  : "${EDGEFLY_IPC:=$(sed -n 's/^EDGEFLY_IPC=//p' "$ENV_FILE")}" "${EDGEFLY_DDS_PROFILE:=$(sed -n 's/^EDGEFLY_DDS_PROFILE=//p' "$ENV_FILE")}"
  export EDGEFLY_IPC EDGEFLY_DDS_PROFILE
  # DDS Security and discovery: the env file's (security on, simple discovery) unless exported.
  : "${EDGEFLY_SECURITY_DIR:=$(sed -n 's/^EDGEFLY_SECURITY_DIR=//p' "$ENV_FILE")}" "${EDGEFLY_DISCOVERY:=$(sed -n 's/^EDGEFLY_DISCOVERY=//p' "$ENV_FILE")}"
  export EDGEFLY_SECURITY_DIR EDGEFLY_DISCOVERY EDGEFLY_PKI_DIR="$WORK/pki"
  if [ "$EDGEFLY_SECURITY_DIR" != none ]; then
    # A fresh PKI per run, readable by the containers' uid 10001 (chown needs root).
    [ "$(id -u)" -eq 0 ] || fail "security is on (EDGEFLY_SECURITY_DIR=$EDGEFLY_SECURITY_DIR) and the PKI for uid 10001 needs root; run as root or export EDGEFLY_SECURITY_DIR=none EDGEFLY_DISCOVERY=auto"
    "$REPO_ROOT/scripts/make-pki" "$WORK/pki" --owner 10001:10001 --days 2 > "$WORK/make-pki.log" 2>&1 \
      || { cat "$WORK/make-pki.log"; fail "scripts/make-pki failed"; }
  else
    mkdir -p "$WORK/pki"
  fi
  local p
  for p in $(seq $((base + 101)) $((base + 108))); do
    if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then fail "port $p already answers on this host (another run?)"; fi
  done
  if grep -q "$(printf ':%04X ' "$EDGEFLY_DISCOVERY_PORT")" /proc/net/udp 2>/dev/null; then
    fail "UDP port $EDGEFLY_DISCOVERY_PORT is already bound on this host"
  fi
  trap cleanup EXIT
  trap 'echo "$TEST_NAME: interrupted"; exit 130' INT TERM
}

# Extra compose profiles and the services start_loop brings up with the MPC (e.g. standby).
EXTRA_PROFILES=()
EXTRA_EDGE_SERVICES=()
dc() {
  timeout "${DC_TIMEOUT:-180}" "${COMPOSE_BIN[@]}" -p "$PROJECT" --env-file "$ENV_FILE" -f "$COMPOSE_FILE" \
    --profile sim --profile record "${EXTRA_PROFILES[@]}" "$@"
}

# Every container's log into the run folder (one compose call); on failure also the last lines.
save_logs() {
  DC_TIMEOUT=60 dc logs --no-color --timestamps > "$WORK/compose.log" 2>&1 || true
  if [ "${1:-}" = show ]; then
    local s
    # Every service that logged (compose v1 names them SERVICE_1, v2 SERVICE-1), in order of appearance.
    for s in $(sed -n 's/^\([a-z0-9-]*\)[_-]1 *|.*/\1/p' "$WORK/compose.log" | awk '!seen[$0]++'); do
      echo "--- $s (last 10 lines)"; grep -E "^${s}[_-]1 " "$WORK/compose.log" | tail -n 10 || true
    done
    # The last 10 lines rarely reach back to what went wrong first: the relays' own account (the
    # command relay's, or the fleet simulator's per vehicle).
    echo "--- relay state changes, rejections, deadline misses (first 25)"
    grep -E "state [A-Z]+ -> |relay [A-Z]+ -> [A-Z]+|rejected|deadline" "$WORK/compose.log" | head -n 25 || true
  fi
}

cleanup() {
  local rc=$?
  trap - EXIT
  if [ -n "${PROJECT:-}" ]; then
    if [ "$rc" -ne 0 ]; then save_logs show; else save_logs; fi
    DC_TIMEOUT=60 dc down --remove-orphans --timeout 5 >/dev/null 2>&1 || true
    # Backstop: anything still labelled with the project (e.g. compose itself timed out).
    local ids; ids=$(docker ps -aq --filter "label=com.docker.compose.project=$PROJECT" 2>/dev/null || true)
    # shellcheck disable=SC2086
    [ -z "$ids" ] || docker rm -f $ids >/dev/null 2>&1 || true
    # With ipc: host a SIGKILLed or force-removed participant leaves its Fast DDS shared-memory
    # segments in the host's /dev/shm. Clean the zombies as uid 10001: it can only remove the
    # image user's segments, and `fastdds shm clean` leaves those of live processes alone.
    timeout 30 docker run --rm --label "com.docker.compose.project=$PROJECT" --network host --ipc host \
      --user 10001:10001 "${EDGEFLY_IMAGE:-$(image_from_env)}" fastdds shm clean > "$WORK/shm-clean.log" 2>&1 || true
    local left; left=$(docker ps -aq --filter "label=com.docker.compose.project=$PROJECT" | wc -l)
    log "cleaned up project $PROJECT ($left container(s) left); run folder $WORK"
  fi
  log "wall time $(elapsed) s, exit $rc"
  exit "$rc"
}

cid_of() { docker ps -aq --filter "label=com.docker.compose.project=$PROJECT" --filter "label=com.docker.compose.service=$1" | head -n 1; }
health_of() { docker inspect -f '{{if .State.Health}}{{.State.Health.Status}}{{else}}none{{end}}' "$1" 2>/dev/null || echo gone; }

# wait_healthy TIMEOUT_S SERVICE...
wait_healthy() {
  local budget=$1; shift
  local deadline=$(( $(date +%s) + budget )) s cid state
  for s in "$@"; do
    cid=""
    while :; do
      [ -n "$cid" ] || cid=$(cid_of "$s")
      if [ -n "$cid" ]; then
        state=$(docker inspect -f '{{.State.Running}} {{if .State.Health}}{{.State.Health.Status}}{{end}} {{.State.ExitCode}}' "$cid")
        [[ $state == "true healthy"* ]] && break
        [[ $state == true* ]] || fail "$s exited (code ${state##* })"
      fi
      [ "$(date +%s)" -lt "$deadline" ] || fail "$s not healthy within $budget s"
      sleep 0.3
    done
    log "ok   $s healthy"
  done
}

# The cgroup v2 folder of a container's main process on the host (systemd or cgroupfs driver,
# pure v2 or the hybrid layout where v2 is mounted at /sys/fs/cgroup/unified).
cgroup_of() {
  local pid; pid=$(docker inspect -f '{{.State.Pid}}' "$1")
  local rel; rel=$(sed -n 's/^0:://p' "/proc/$pid/cgroup")
  local mnt=/sys/fs/cgroup
  [ -f /sys/fs/cgroup/unified/cgroup.controllers ] && mnt=/sys/fs/cgroup/unified
  [ -n "$rel" ] && [ -f "$mnt$rel/cpu.stat" ] || return 1
  echo "$mnt$rel"
}

# Starts the loop in the launch file's order (bringup/launch/loopback.launch.yaml): edge (discovery,
# MPC) and robot (vehicle, relay) healthy, then the recorder (it runs until stop_recorder;
# EDGEFLY_RECORD_S is only a safety bound), then the reference generator, so the recorder sees the
# flight from its first reference and the CPU averages cover the flight only. Sets T_FLIGHT_NS
# when the reference generator is healthy (= the trajectory is being published).
start_loop() {
  export EDGEFLY_RECORD_S=${EDGEFLY_RECORD_S:-300}
  local edge=(discovery mpc "${EXTRA_EDGE_SERVICES[@]}")
  log "up: ${edge[*]} state-publisher command-relay (project $PROJECT, domain $EDGEFLY_DOMAIN_ID, discovery $EDGEFLY_DISCOVERY (server :$EDGEFLY_DISCOVERY_PORT), security dir $EDGEFLY_SECURITY_DIR, DDS interfaces '${EDGEFLY_DDS_INTERFACES:-all}', ipc $EDGEFLY_IPC, $EDGEFLY_DDS_PROFILE)"
  dc up -d "${edge[@]}" state-publisher command-relay > "$WORK/up.log" 2>&1 || { cat "$WORK/up.log"; fail "docker-compose up failed"; }
  wait_healthy 90 "${edge[@]}" state-publisher command-relay
  if [ -n "${WITH_MPC_CGROUP:-}" ]; then
    local cg; cg=$(cgroup_of "$(cid_of mpc)") || fail "no cgroup v2 cpu.stat for the MPC container"
    export EDGEFLY_RECORDER_CPU_CGROUPS="mpc=/host$cg"
    log "MPC cgroup: $cg"
  fi
  dc up -d --no-deps recorder >> "$WORK/up.log" 2>&1 || { cat "$WORK/up.log"; fail "recorder did not start"; }
  wait_healthy 60 recorder
  dc up -d --no-deps reference-generator >> "$WORK/up.log" 2>&1 || { cat "$WORK/up.log"; fail "the reference generator did not start"; }
  wait_healthy 60 reference-generator
  T_FLIGHT_NS=$(date +%s%N)
}

# sleep_until_flight S: sleeps until S seconds after T_FLIGHT_NS.
sleep_until_flight() {
  local left_ms=$(( $1 * 1000 - ($(date +%s%N) - T_FLIGHT_NS) / 1000000 ))
  [ "$left_ms" -le 0 ] || sleep "$(printf '%d.%03d' $((left_ms / 1000)) $((left_ms % 1000)))"
}

# stop_recorder: SIGTERM (a clean stop: it writes summary.json, exits 0); sets SUMMARY.
stop_recorder() {
  local cid; cid=$(cid_of recorder)
  [ "$(docker inspect -f '{{.State.Running}}' "$cid")" = true ] || fail "the recorder ended early (code $(docker inspect -f '{{.State.ExitCode}}' "$cid"))"
  timeout 60 docker stop -t 20 "$cid" >/dev/null || fail "docker stop of the recorder failed"
  local code; code=$(docker inspect -f '{{.State.ExitCode}}' "$cid")
  [ "$code" = 0 ] || { docker logs --tail 20 "$cid"; fail "recorder exited with $code"; }
  SUMMARY="$EDGEFLY_RUNS_DIR/$EDGEFLY_RUN_NAME/summary.json"
  [ -f "$SUMMARY" ] || fail "no $SUMMARY"
  load_summary
  log "recorded $(( ($(date +%s%N) - T_FLIGHT_NS) / 1000000000 )) s of flight; summary: $SUMMARY"
}

# load_summary: flattens summary.json once into S[dotted.key] (lists as JSON), so the checks below
# cost no further process starts (this host is often heavily loaded).
declare -A S
load_summary() {
  local k v
  while IFS=$'\t' read -r k v; do S[$k]=$v; done < <(python3 "$REPO_ROOT/test/tools/verdicts.py" flatten "$SUMMARY")
}
j() { echo "${S[$1]-missing}"; }

# check NAME VALUE OP BOUND: numeric assertion that prints the number either way.
CHECK_FAILED=0  # read by the sourcing test after its checks
export CHECK_FAILED
check() {
  if awk -v a="$2" -v op="$3" -v b="$4" 'BEGIN { if (a !~ /^-?[0-9.eE+-]+$/) exit 1;
      ok = (op == "<") ? a < b : (op == "<=") ? a <= b : (op == ">") ? a > b : a >= b; exit !ok }'; then
    echo "ok   $1 = $2 ($3 $4)"
  else
    echo "FAIL $1 = $2 (want $3 $4)"; CHECK_FAILED=1
  fi
}

# The exit protocol of a timed test (test/tools/timed_test.py): 0 pass, 1 FAIL, 3 STALL.
# shellcheck source=test/tools/verdict.sh
source "$REPO_ROOT/test/tools/verdict.sh"
# verdict RUN_FOLDER_OR_PARENT CHECK_SCRIPT ARGS...: runs test/tools/check_run.py (or check_fleet.py)
# and folds its 0/1/3 into VERDICT_RC.
VERDICT_RC=0
verdict() {
  local rc=0
  python3 "$REPO_ROOT/test/tools/$1" "${@:2}" || rc=$?
  VERDICT_RC=$(verdict_worst "$VERDICT_RC" "$rc")
}
# finish WHAT: ends the test: a FAIL (a bash check here, or a verdict's 1) exits 1; else a STALL
# (every failed timing check overlapped a measured host stall) exits 3; else PASS.
finish() {
  local rc; rc=$(verdict_worst "$VERDICT_RC" "$CHECK_FAILED")
  [ "$rc" != 1 ] || fail "$1 (numbers above)"
  if [ "$rc" = 3 ]; then log "STALL: failures explained by measured host stalls (above)"; exit 3; fi
  log "PASS"
  exit 0
}

# check_security_logs SERVICE...: with security on (EDGEFLY_SECURITY_DIR != none), each service's log
# must show its participant on DDS Security with simple discovery (the compose defaults).
check_security_logs() {
  [ "$EDGEFLY_SECURITY_DIR" != none ] || { echo "note security off (EDGEFLY_SECURITY_DIR=none): not checked"; return 0; }
  local s
  for s in "$@"; do
    # grep reads to the end (no -q): an early exit would SIGPIPE docker logs and fail the pipefail pipeline.
    if docker logs "$(cid_of "$s")" 2>&1 | grep "DDS: .*discovery simple.*security on" > /dev/null; then echo "ok   $s: DDS Security on, simple discovery"
    else echo "FAIL $s: its log has no 'DDS: ... discovery simple ... security on'"; CHECK_FAILED=1; fi
  done
}
