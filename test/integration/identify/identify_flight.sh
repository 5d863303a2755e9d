#!/usr/bin/env bash
# Integration test of edgefly-identify on a real recorded flight (processes over DDS on loopback):
#   1. fly TRAJECTORY (figure8) with the MPC's generic built-in model (bringup/uav1/mpc.yaml without
#      its identified `model:` block) and record it,
#   2. identify the model: the fit must converge, lower the 10-step prediction error of vx, vy and
#      give a config that edgefly-mpc accepts,
#   3. fly the same trajectory again with the identified config: RMS tracking error after the ramp
#      <= 1.05 x the default run's (+ 5 mm for run-to-run jitter of the real-time loop); both runs
#      must have RTT p99 <= 20 ms, else the host was overloaded and the comparison fails as void.
# Uses the fixed metrics ports 9101-9106 (run it serially). Leaves runs/it-identify-*-$$/.
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
identify="${EDGEFLY_IDENTIFY:-$bin/edgefly-identify}"
trajectory="${TRAJECTORY:-figure8}"
duration="${DURATION:-35}"
cd "$root"
export PATH="$bin:$PATH"
run_a="it-identify-default-$$"
run_b="it-identify-identified-$$"

# make_cfg DIR MPC_YAML: a config folder = bringup/uav1 with mpc.yaml replaced (the launch file takes CFG).
make_cfg() {
  mkdir -p "$1/uav1"
  ln -sfn "$root/bringup/urdf" "$1/urdf"
  for f in bringup/uav1/*.yaml; do
    [ "$(basename "$f")" = mpc.yaml ] || ln -sfn "$root/$f" "$1/uav1/$(basename "$f")"
  done
  cp "$2" "$1/uav1/mpc.yaml"
}
# The shipped mpc.yaml carries the identified model already: start from the generic built-in one.
mkdir -p "runs/$run_a"
python3 test/tools/verdicts.py strip-key bringup/uav1/mpc.yaml "runs/$run_a/mpc-generic.yaml" model
make_cfg "runs/$run_a/cfg-generic" "runs/$run_a/mpc-generic.yaml"

echo "== 1. flight with the generic model ($trajectory, ${duration} s)"
timeout 150 edgefly-launch bringup/launch/loopback.launch.yaml --color never \
  --var TRAJECTORY="$trajectory" --var DURATION="$duration" --var RUN_NAME="$run_a" --var DS_PORT=11914 \
  --var CFG="$root/runs/$run_a/cfg-generic/uav1"

echo "== 2. identification"
"$identify" "runs/$run_a" --base-config "runs/$run_a/mpc-generic.yaml" --out "runs/$run_a/mpc-identified.yaml" \
  --report-json "runs/$run_a/identify.json"
edgefly-mpc --config "runs/$run_a/mpc-identified.yaml" --print-config > /dev/null
cfg="runs/$run_a/cfg/uav1"
make_cfg "runs/$run_a/cfg" "runs/$run_a/mpc-identified.yaml"

echo "== 3. flight with the identified model"
timeout 150 edgefly-launch bringup/launch/loopback.launch.yaml --color never \
  --var TRAJECTORY="$trajectory" --var DURATION="$duration" --var RUN_NAME="$run_b" --var DS_PORT=11914 \
  --var CFG="$root/$cfg"

python3 test/tools/verdicts.py identify "runs/$run_a" "runs/$run_b"
