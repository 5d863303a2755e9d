#!/usr/bin/env bash
# Integration test: the ablation modes of the tolerance sweep (scripts/bench-tolerance) are what they
# say. Four 10 s flights of the realistic profile (the paper's slower circle), the edge ones through edgefly-link-emulator at a
# constant 40 ms each way (a round trip of >= 80 ms = 8 plan steps):
#   edge-nocomp   delay.compensation=false, playback=on_arrival: every command's delay compensation
#                 is 0 (the MPC then solves from the measured state: the unit test
#                 MpcController.CompensationOffSolvesFromTheMeasuredStateWithPlansInFlight), and the
#                 relay's output is step 0 of the newest plan
#   timed-nocomp  compensation off, playback=timed (positive control of the playback check: the
#                 relay plays step ~RTT/dt, not step 0)
#   edge-comp     compensation on (positive control of the MPC check: the prediction is ~ the RTT)
#   onboard       loopback.launch.yaml: no link emulator runs, the round trip is that of loopback
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
cd "$root"
export PATH="$bin:$PATH"
export EDGEFLY_DDS_INTERFACES="${EDGEFLY_DDS_INTERFACES-127.0.0.1}"
run="it-ablation-$$"
cfg="runs/$run/profile"
mkdir -p "$cfg"
# The realistic profile with a constant 40 ms link: every command's plan step is then known.
for c in command_relay mpc recorder state_publisher; do
  cp "bringup/profiles/realistic/$c.yaml" "$cfg/"
done
# The paper's reference (the base 20 s circle): the uncompensated loop flies the realistic 5 s circle
# at 40 ms each way with saturated, fast-changing commands, and the relay's slew limit would then
# hide which step it plays. For the same reason the slew limits are lifted: the relay's output is
# the played plan step itself (the unit tests RelayPlayback.* check the playback with them too).
cp bringup/profiles/paper/reference_generator.yaml "$cfg/"
# The relay ticks at 250 Hz, not at the plans' 100 Hz: at 100 Hz its tick keeps one phase to the
# plans' arrival for the whole flight, and when that phase falls within a millisecond of an arrival
# (about a third of flights) almost no tick is more than 1 ms after the newest plan, so the check below
# had 3 to 27 ticks to judge (CI, stop 21). At 250 Hz the ticks take five phases 2 ms apart in every
# 20 ms, and at least three of them are 1-8 ms after an arrival, whatever the offset.
cat >> "$cfg/command_relay.yaml" <<'EOF'
rate_hz: 250
vehicle: {tilt_rate_rad_s: 1000.0, thrust_rate_mps3: 100000.0}
EOF
cat > "$cfg/link_emulator.yaml" <<'EOF'
uplink: {delay_ms: 40, jitter_ms: 0, distribution: constant, tail_pct: 0, burst_enter_pct: 0}
downlink: {delay_ms: 40, jitter_ms: 0, distribution: constant, tail_pct: 0, burst_enter_pct: 0}
outages: {per_min: 0}
EOF
fly() {  # fly NAME LAUNCH [--var ...]
  local name="$1" launch="$2"; shift 2
  timeout 60 edgefly-launch "bringup/launch/$launch.launch.yaml" --color never --var TRAJECTORY=circle \
    --var DURATION=10 --var RUN_NAME="$run/$name" --var PROFILE_CFG="$root/$cfg" "$@" > "runs/$run/$name.log" 2>&1 \
    || { echo "FAIL: flight $name: edgefly-launch failed (runs/$run/$name.log)"; tail -n 20 "runs/$run/$name.log"; exit 1; }
}
fly edge-nocomp wifi --var MPC_EXTRA=delay.compensation=false --var RELAY_EXTRA=playback=on_arrival
fly timed-nocomp wifi --var MPC_EXTRA=delay.compensation=false --var RELAY_EXTRA=playback=timed
fly edge-comp wifi --var MPC_EXTRA=delay.compensation=true --var RELAY_EXTRA=playback=timed
fly onboard loopback --var DS_PORT=11914
python3 - "runs/$run" <<'PY'
import bisect, csv, json, os, statistics, sys
run = sys.argv[1]
failures = []


def check(name, value, ok, bound):
    print(f"  {'ok  ' if ok else 'FAIL'} {name}: {value} ({bound})")
    if not ok:
        failures.append(name)


def rows(flight, name):
    return list(csv.DictReader(open(os.path.join(run, flight, name))))


def step0_share(flight):
    """Share of relay outputs in NOMINAL (after the first 3 s, 1-8 ms after the newest plan arrived)
    equal, in roll and pitch, to step 0 of one of the two newest plans received before the tick (the recorder hears them from the same
    link writer as the relay, within a millisecond)."""
    cmds = [(float(r["t_s"]), float(r["roll0_rad"]), float(r["pitch0_rad"])) for r in rows(flight, "command.csv")]
    cmds.sort()
    t_cmd = [c[0] for c in cmds]
    status = [(float(r["t_s"]), r["state"]) for r in rows(flight, "relay_status.csv")]
    t_status = [s[0] for s in status]
    t_first = next(t for t, s in status if s == "NOMINAL")
    n = hit = 0
    ages = []
    for r in rows(flight, "attitude_command.csv"):
        t = float(r["t_s"])
        i = bisect.bisect_right(t_status, t) - 1
        if t < t_first + 3.0 or i < 0 or status[i][1] != "NOMINAL":
            continue
        j = bisect.bisect_right(t_cmd, t + 0.001)
        cands = cmds[max(0, j - 2):j]
        # Only ticks within 1-8 ms of the newest plan's arrival (recorder clock): there on_arrival must
        # play step 0 (a tick 10 ms or more after it plays step 1, as it should, when the next command
        # is late under load).
        if not cands:
            continue
        age = t - cands[-1][0]
        ages.append(age)
        if not 0.001 <= age <= 0.008:
            continue
        n += 1
        roll, pitch = float(r["roll_rad"]), float(r["pitch_rad"])
        hit += any(abs(roll - c[1]) < 1e-5 and abs(pitch - c[2]) < 1e-5 for c in cands)
    if n <= 200:  # say why there was little to judge: where the ticks fell after the newest plan
        hist = [0] * 11
        for a in ages:
            hist[min(10, max(0, int(a * 1e3)))] += 1
        print(f"  {flight}: ticks by ms after the newest plan (0..9, >=10): {hist}")
    return hit / n if n else float("nan"), n


def summary(flight):
    return json.load(open(os.path.join(run, flight, "summary.json")))


def delay_comp(flight):
    return [float(r["delay_comp_s"]) for r in rows(flight, "command.csv")]


print("edge-nocomp: compensation off end to end")
d = delay_comp("edge-nocomp")
check("commands recorded", len(d), len(d) > 500, "> 500")
check("largest delay compensation of any command [s]", max(d), max(d) == 0.0, "== 0: the MPC predicted nothing")
rtt = summary("edge-nocomp")["timing"]["rtt_ms"]["median"]
check("RTT median [ms]", round(rtt, 1), rtt >= 80, ">= 80: the 40 + 40 ms link is in the loop")
share, n = step0_share("edge-nocomp")
check(f"relay outputs that are step 0 of the newest plan (of {n})", round(share, 3), n > 200 and share >= 0.95, "n > 200, >= 0.95")
print("timed-nocomp (positive control of the playback check)")
share_t, n_t = step0_share("timed-nocomp")
check(f"relay outputs that are step 0 of the newest plan (of {n_t})", round(share_t, 3), n_t > 200 and share_t <= 0.2,
      "<= 0.2: timed playback plays step ~RTT/dt")
print("edge-comp (positive control of the MPC check)")
dc = delay_comp("edge-comp")
rtt_c = summary("edge-comp")["timing"]["rtt_ms"]["median"]
med = statistics.median(dc) * 1e3
check("median delay compensation [ms]", round(med, 1), abs(med - rtt_c) < 15 and med > 60,
      f"within 15 ms of the RTT median {rtt_c:.1f} ms")
print("onboard: no emulated link")
plan = open(os.path.join(run, "onboard", "launch.plan.txt")).read()
check("edgefly-link-emulator in the onboard launch plan", "edgefly-link-emulator" in plan,
      "edgefly-link-emulator" not in plan, "absent")
check("link_emulator.json written", os.path.exists(os.path.join(run, "onboard", "link_emulator.json")),
      not os.path.exists(os.path.join(run, "onboard", "link_emulator.json")), "absent")
edge_plan = open(os.path.join(run, "edge-nocomp", "launch.plan.txt")).read()
check("positive control: edgefly-link-emulator in the edge launch plan", "edgefly-link-emulator" in edge_plan,
      "edgefly-link-emulator" in edge_plan, "present")
rtt_o = summary("onboard")["timing"]["rtt_ms"]["median"]
check("onboard RTT median [ms]", round(rtt_o, 2), rtt_o < 5, "< 5: loopback, no emulated delay")
if failures:
    print("FAIL: " + ", ".join(failures))
    sys.exit(1)
print("ablation modes: all checks passed")
PY
