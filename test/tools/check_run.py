#!/usr/bin/env python3
"""Asserts on a run folder written by edgefly-recorder; prints every figure it checked, exits 1 on
any failed check. Used by the closed-loop integration and system tests.

  check_run.py RUN_DIR [--rms-max M] [--max-error-max M] [--rtt-p99-max MS] [--chain-min F]
               [--final-state S] [--states-include A,B] [--states-exclude A,B] [--min-commands N]
               [--landed] [--drift-max M] [--rejected-min N] [--gap-max-ms MS]
"""
import argparse
import csv
import json
import math
import os
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--rms-max", type=float)
    ap.add_argument("--max-error-max", type=float)
    ap.add_argument("--rtt-p99-max", type=float)
    ap.add_argument("--chain-min", type=float)
    ap.add_argument("--final-state")
    ap.add_argument("--states-include")
    ap.add_argument("--states-exclude")
    ap.add_argument("--min-commands", type=int, default=1)
    ap.add_argument("--gap-max-ms", type=float, help="longest gap between accepted commands (relay.max_command_gap_ms)")
    ap.add_argument("--landed", action="store_true", help="vehicle ends below 0.3 m")
    ap.add_argument("--drift-max", type=float, help="horizontal drift from first COAST to the end [m]")
    a = ap.parse_args()
    path = os.path.join(a.run, "summary.json")
    if not os.path.exists(path):
        print(f"FAIL: {path} missing (the recorder did not finish; see {a.run}/logs)")
        return 1
    s = json.load(open(path))
    failures = []

    def check(name, value, ok, bound):
        print(f"  {'ok  ' if ok else 'FAIL'} {name}: {value} ({bound})")
        if not ok:
            failures.append(name)

    rel = s["relay"]
    check("commands accepted", rel["accepted"], rel["accepted"] >= a.min_commands, f">= {a.min_commands}")
    if a.rms_max is not None:
        v = s["tracking"]["rms_error_after_ramp_m"]
        check("RMS error after ramp [m]", round(v, 4), s["tracking"]["samples"] > 0 and v <= a.rms_max, f"<= {a.rms_max}")
    if a.max_error_max is not None:
        v = s["tracking"]["max_error_after_ramp_m"]
        check("max error after ramp [m]", round(v, 4), v <= a.max_error_max, f"<= {a.max_error_max}")
    if a.rtt_p99_max is not None:
        v = s["timing"]["rtt_ms"]["p99"]
        check("RTT p99 [ms]", round(v, 3), 0 < v <= a.rtt_p99_max, f"<= {a.rtt_p99_max}")
    if a.chain_min is not None:
        v = s["timing"]["complete_chain_fraction"]
        check("complete timing chain", round(v, 4), v >= a.chain_min, f">= {a.chain_min}")
    if a.gap_max_ms is not None:
        v = rel["max_command_gap_ms"]
        check("longest gap between accepted commands [ms]", round(v, 1), v <= a.gap_max_ms, f"<= {a.gap_max_ms:g}")
    if a.final_state:
        check("relay final state", rel["final_state"], rel["final_state"] == a.final_state, f"== {a.final_state}")
    seq = rel["state_sequence"]
    if a.states_include:
        for st in a.states_include.split(","):
            check(f"relay visited {st}", " -> ".join(seq), st in seq, "must include")
    if a.states_exclude:
        for st in a.states_exclude.split(","):
            check(f"relay never {st}", " -> ".join(seq), st not in seq, "must exclude")
    if a.landed or a.drift_max is not None:
        odom = list(csv.DictReader(open(os.path.join(a.run, "odometry.csv"))))
        status = list(csv.DictReader(open(os.path.join(a.run, "relay_status.csv"))))
        if a.landed:
            z = float(odom[-1]["z_m"])
            check("final altitude [m]", round(z, 3), z < 0.3, "< 0.3 (landed)")
        if a.drift_max is not None:
            t_fault = next((float(r["t_s"]) for r in status if r["state"] == "COAST"), None)
            if t_fault is None:
                check("horizontal drift after fault", "no COAST seen", False, f"<= {a.drift_max}")
            else:
                p0 = min(odom, key=lambda r: abs(float(r["t_s"]) - t_fault))
                d = max(math.hypot(float(r["x_m"]) - float(p0["x_m"]), float(r["y_m"]) - float(p0["y_m"]))
                        for r in odom if float(r["t_s"]) >= t_fault)
                check("max horizontal drift after fault [m]", round(d, 3), d <= a.drift_max, f"<= {a.drift_max}")
    print(f"check_run: {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
