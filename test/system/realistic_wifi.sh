#!/usr/bin/env bash
# System test: 20 s of the realistic profile (bringup/profiles/realistic: VIO-like odometry noise,
# 3 m/s wind with 1 m/s gusts, the 5 s circle at 15-21 degrees of tilt) over the emulated WiFi of
# that profile (heavy-tailed jitter, loss bursts, random outages), delay compensation on. Asserts
# bounded tracking on the true state and a complete timing chain. The bounds come from the
# tolerance sweep's realistic-WiFi point (docs/results.md, "Tolerance sweep (default size)"): the
# largest RMS and max error of its compensated flights, with the margin stated below.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
cd "$root"
export PATH="$bin:$PATH"
export EDGEFLY_DDS_INTERFACES="${EDGEFLY_DDS_INTERFACES-127.0.0.1}"
run="st-realistic-wifi-$$"
# The realistic-WiFi point, compensated, on the profile's RTI (2026-12-25, quiet machine, 15 s each):
# the default sweep (scripts/bench-tolerance, 2 seeds, docs/figures/tolerance) RMS 0.092-0.101 m, max
# 0.117-0.120 m; the RTI A/B flights (3 seeds, docs/figures/rti-over-dds-20261225) RMS 0.084-0.098 m,
# max 0.104-0.125 m. Bounds: the worst of the five x 1.5, rounded up (this flight is 20 s, so it meets
# more of the link's outages, and CI's machine is not the one measured).
rms_max=0.16           # >= 0.101 x 1.5
max_error_max=0.19     # >= 0.125 x 1.5
timeout 150 edgefly-launch bringup/launch/wifi.launch.yaml --color never --var PROFILE=realistic \
  --var TRAJECTORY=circle --var DURATION=20 --var RUN_NAME="$run"
# The relay may COAST through an outage of the link (they are part of the profile); it must not need
# its own position hold for long, and must end NOMINAL.
python3 test/tools/check_run.py "runs/$run" --rms-max "$rms_max" --max-error-max "$max_error_max" --chain-min 0.99 \
  --final-state NOMINAL --states-exclude LAND --min-commands 800
# The score is on the exact state, and the link really was the realistic one.
python3 test/tools/verdicts.py realistic-link "runs/$run"
