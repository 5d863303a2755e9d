#!/usr/bin/env bash
# Ecosystem test 1: a short closed-loop flight through the launcher (bringup/launch/loopback.launch.yaml),
# then its flight.mcap read by the MCAP project's own TypeScript reader and the ROS 2 message
# decoders Foxglove uses (mcap_check.mjs): every channel's count against the CSVs, decoded values
# against the CSVs, and the Foxglove layout's paths. Then five broken copies of the same file,
# each of which the same check must reject (the test can fail).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
cd "$root"
export PATH="$bin:$PATH"
command -v node >/dev/null || { echo "SKIP: node not found (scripts/setup --tools installs it)"; exit 77; }
[ -d test/ecosystem/node_modules/@mcap/core ] && [ -d test/ecosystem/node_modules/fzstd ] ||
  { echo "SKIP: test/ecosystem/node_modules incomplete (scripts/setup --tools runs npm ci there)"; exit 77; }
run="it-mcap-$$"
timeout 120 edgefly-launch bringup/launch/loopback.launch.yaml --color never \
  --var TRAJECTORY=circle --var DURATION=14 --var RUN_NAME="$run" --var DS_PORT=11921
[ -s "runs/$run/flight.mcap" ] || { echo "FAIL: the recorder wrote no runs/$run/flight.mcap"; exit 1; }
echo "flight.mcap: $(stat -c %s "runs/$run/flight.mcap") bytes"
node test/ecosystem/mcap_check.mjs "runs/$run" --layout docs/foxglove-layout.json
for mode in truncated chunk schema-name schema-field encoding; do
  node test/ecosystem/mcap_check.mjs "runs/$run" --broken "$mode"
done
