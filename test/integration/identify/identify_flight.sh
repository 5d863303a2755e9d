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
python3 - bringup/uav1/mpc.yaml "runs/$run_a/mpc-generic.yaml" <<'PY'
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
assert "model" in c, "bringup/uav1/mpc.yaml has no model block: this test's premise changed"
del c["model"]
yaml.safe_dump(c, open(sys.argv[2], "w"), sort_keys=False)
PY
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

python3 - "runs/$run_a" "runs/$run_b" <<'PY'
import json, sys
a, b = sys.argv[1], sys.argv[2]
fit = json.load(open(f"{a}/identify.json"))
ok = True
def check(cond, text):
    global ok
    ok = ok and cond
    print(f"  {'ok  ' if cond else 'FAIL'} {text}")
check(fit["solver"]["usable"], "fit usable: " + fit["solver"]["report"])
for ch in ("vx_mps", "vy_mps"):
    before = fit["residual_rms"]["horizon"]["before"][ch]
    after = fit["residual_rms"]["horizon"]["after"][ch]
    check(after < before, f"{ch} 10-step prediction RMS {before:.5f} -> {after:.5f}")
for name, p in fit["parameters"].items():
    print(f"       {p['key']:32s} {p['initial']:9.4f} -> {p['identified']:9.4f} (+- {p['stddev']:.2g})")
# The simulated Firefly's attitude loop is tuned to K ~ 1, tau ~ 0.1 s (attitude_controller.hpp).
for name in ("roll_gain", "pitch_gain"):
    check(0.8 <= fit["parameters"][name]["identified"] <= 1.2, f"{name} within [0.8, 1.2]")
for name in ("roll_time_constant_s", "pitch_time_constant_s"):
    check(0.05 <= fit["parameters"][name]["identified"] <= 0.2, f"{name} within [0.05, 0.2] s")
check(0.9 <= fit["parameters"]["thrust_scale"]["identified"] <= 1.1, "thrust_scale within [0.9, 1.1]")
sa, sb = json.load(open(f"{a}/summary.json")), json.load(open(f"{b}/summary.json"))
# Tracking of a real-time loop on a loaded host is dominated by late plans: compare only healthy runs.
for name, s in (("default", sa), ("identified", sb)):
    p99 = s["timing"]["rtt_ms"]["p99"]
    check(p99 <= 20.0, f"{name} run: RTT p99 {p99:.1f} ms <= 20 (else the host is overloaded and the comparison is void)")
ra, rb = sa["tracking"], sb["tracking"]
ea, eb = ra["rms_error_after_ramp_m"], rb["rms_error_after_ramp_m"]
check(ra["samples"] > 0 and rb["samples"] > 0, f"tracking samples {ra['samples']}, {rb['samples']}")
check(eb <= 1.05 * ea + 0.005, f"RMS tracking error after ramp: default {ea:.4f} m, identified {eb:.4f} m (<= 1.05 x + 5 mm)")
sys.exit(0 if ok else 1)
PY
