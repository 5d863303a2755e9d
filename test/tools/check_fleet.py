#!/usr/bin/env python3
"""Verdict on a fleet's run folders (RUN_PARENT/uav1 .. uavN, one per vehicle, written by the fleet's
recorders): check_run.py's checks on each vehicle (the flags after the vehicle count are check_run's),
then that the fleet really is N different vehicles (N distinct altitudes, layout.altitude_m). With
--relay-feedback (first after the count): every vehicle's MPC in RUN_PARENT/mpc_fleet_*.json took
the relay's status as feedback and predicted with it in at least 90 % of its solves. Exit 0 / 1 / 3
as check_run.py: 1 if any vehicle FAILs, 3 if every failure was a STALL.
Used by system.fleet.four_vehicles and system.docker.compose_fleet.

  check_fleet.py RUN_PARENT --vehicles N [--relay-feedback] [check_run.py flags...]
"""
import glob
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_run  # noqa: E402
import stalls  # noqa: E402
from run_folder import num  # noqa: E402


def main(argv):
    if len(argv) < 3 or argv[1] != "--vehicles":
        print(__doc__)
        return 2
    parent, n, flags = argv[0], int(argv[2]), argv[3:]
    feedback = bool(flags) and flags[0] == "--relay-feedback"
    if feedback:
        flags = flags[1:]
    codes = []
    for k in range(1, n + 1):
        print(f"uav{k}:", flush=True)
        codes.append(check_run.main([os.path.join(parent, f"uav{k}"), *flags, "--label", f"uav{k}"]))
    print("fleet:", flush=True)
    v = stalls.Verdict(None, label="fleet")
    alts, gaps = [], []
    for k in range(1, n + 1):
        path = os.path.join(parent, f"uav{k}", "summary.json")
        if os.path.exists(path):
            with open(path) as f:
                s = json.load(f)
            alts.append(num(s.get("layout", {}).get("altitude_m")))
            gaps.append(round(num(s["relay"].get("max_command_gap_ms")), 1))
    v.count("vehicles with a summary.json", len(alts), n)
    ok = all(a == a for a in alts) and len({round(a, 3) for a in alts}) == n
    v.check("distinct altitudes (layout.altitude_m)", alts, ok, f"{n} different")
    print(f"  note longest gap between accepted commands [ms]: {gaps}")
    if feedback:
        # What the vehicle flew, from its relay to its MPC (RelayStatus.applied*): not a timing check.
        mpcs = {}
        for path in sorted(glob.glob(os.path.join(parent, "mpc_fleet_*.json"))):
            with open(path) as f:
                mpcs.update(json.load(f).get("vehicles", {}))
        for k in range(1, n + 1):
            m = mpcs.get(f"uav{k}", {})
            fb = m.get("relay_feedback", {})
            solves = m.get("solves", 0)
            v.count(f"uav{k} MPC solves (mpc_fleet_*.json)", solves, 100)
            v.count(f"uav{k} relay statuses taken as feedback", fb.get("taken", 0), 1)
            share = fb.get("solves_with", 0) / solves if solves else float("nan")
            v.check(f"uav{k} solves predicted with the relay's feedback", f"{fb.get('solves_with')} of {solves}",
                    share >= 0.9, ">= 90 %")
    codes.append(v.finish("check_fleet"))
    return stalls.exit_code_of(codes)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
