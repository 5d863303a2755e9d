#!/usr/bin/env python3
"""Verdict on a fleet's run folders (RUN_PARENT/uav1 .. uavN, one per vehicle, written by the fleet's
recorders): check_run.py's checks on each vehicle (the flags after the vehicle count are check_run's),
then that the fleet really is N different vehicles (N distinct altitudes, layout.altitude_m). Exit
0 / 1 / 3 as check_run.py: 1 if any vehicle FAILs, 3 if every failure was a STALL.
Used by system.fleet.four_vehicles and system.docker.compose_fleet.

  check_fleet.py RUN_PARENT --vehicles N [check_run.py flags...]
"""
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
    codes.append(v.finish("check_fleet"))
    return stalls.exit_code_of(codes)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
