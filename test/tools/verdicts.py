#!/usr/bin/env python3
"""The verdicts and tables of the shell tests that are not a generic run-folder check (those are
check_run.py's flags), one subcommand per test, in one place instead of inline Python in each script.
Each check prints one line as check_run.py does ("  ok  name: value (bound)" / "  FAIL ...", through
stalls.Verdict); a verdict exits 0 (all ok) or 1 (a FAIL); none of these checks is a timing check, so
none is ever a STALL.

  verdicts.py realistic-link RUN        the link really was the realistic one, tracking scored on the
                                        exact state (test/system/realistic_wifi.sh)
  verdicts.py identify RUN_A RUN_B      the identified model against the generic one
                                        (test/integration/identify/identify_flight.sh)
  verdicts.py ablation RUN              the tolerance sweep's ablation modes (test/integration/ablation.sh)
  verdicts.py strip-key IN OUT KEY      a YAML file without its top-level KEY (which it must have)
  verdicts.py mcap-overhead-row RUN MODE T0 C0 T1 C1 CLK_TCK
                                        one JSON row of a flight (test/ecosystem/mcap_overhead.sh)
  verdicts.py mcap-overhead-medians OUT the medians per mode of those rows (stdin), written to OUT
  verdicts.py compare-bare OUT NAME=SUMMARY...
                                        the bare-vs-docker table, written to OUT as JSON
                                        (test/system/docker/compare_bare.sh)
  verdicts.py flatten SUMMARY           summary.json as "a.b.c<TAB>value" lines, lists as JSON
                                        (test/system/docker/lib.sh's load_summary)
  verdicts.py mpc-feedback MPC_LOG      the relay's applied-input feedback reached edgefly-mpc: its
                                        "done:" line (test/integration/closed_loop.sh circle)
"""
import argparse
import bisect
import csv
import json
import os
import re
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stalls  # noqa: E402


def load_json(path):
    with open(path) as f:
        return json.load(f)


def statement(v, ok, text):
    """A check whose line is a statement alone, no value and bound ("  ok  TEXT" / "  FAIL TEXT")."""
    v.checks.append(stalls.Check(text, "", ok, ""))
    print(f"  {'ok  ' if ok else 'FAIL'} {text}", flush=True)
    return ok


# ---------------------------------------------------------------------------------------------------
# Verdicts
# ---------------------------------------------------------------------------------------------------
def realistic_link(run):
    """The score is on the exact state, and the link really was the realistic one: delay spikes of the
    heavy tail and losses of the Gilbert-Elliott chain drawn (link_emulator.json, both directions)."""
    s = load_json(f"{run}/summary.json")
    link = load_json(f"{run}/link_emulator.json")
    v = stalls.Verdict()
    topic = s["tracking"].get("odometry_topic")
    v.check("tracking scored on", topic, topic == "ground_truth/odometry", "== ground_truth/odometry")
    spikes = link["uplink"]["delay_spikes"] + link["downlink"]["delay_spikes"]
    v.check("delay spikes drawn (both directions)", spikes, spikes > 0, "> 0: the heavy tail is on")
    lost = link["uplink"]["lost_in_burst"] + link["downlink"]["lost_in_burst"]
    v.check("samples lost in bursts", lost, lost > 0, "> 0: the Gilbert-Elliott chain is on")
    return v.code()


# edgefly-mpc's last line (mpc_node.cpp, log_summary).
MPC_DONE = re.compile(r"done: (\d+) solves, (\d+) safe plans; relay feedback: (\d+) statuses taken, (\d+) refused; "
                      r"(\d+) solves predicted with it, (\d+) without")
FEEDBACK_SHARE_MIN = 0.9


def mpc_feedback(log):
    """edgefly-mpc took the relay's status as what the vehicle flew (RelayStatus.applied*) and predicted
    with it: statuses taken, none refused, and at least FEEDBACK_SHARE_MIN of the solves used it (the
    first ones, before the first status, cannot)."""
    v = stalls.Verdict()
    with open(log) as f:
        found = [m for m in map(MPC_DONE.search, f) if m]
    v.count("edgefly-mpc 'done:' lines", len(found), 1)
    if found:
        solves, _, taken, refused, with_fb, _ = (int(x) for x in found[-1].groups())
        v.count("relay statuses taken as feedback", taken, 1)
        v.check("relay statuses refused", refused, refused == 0, "== 0")
        share = with_fb / solves if solves else float("nan")
        v.check("solves predicted with the relay's feedback", f"{with_fb} of {solves}", share >= FEEDBACK_SHARE_MIN,
                f">= {FEEDBACK_SHARE_MIN:.0%}")
    return v.code()


# The simulated Firefly's attitude loop is tuned to K ~ 1, tau ~ 0.1 s (attitude_controller.hpp).
IDENTIFY_GAIN = (0.8, 1.2)
IDENTIFY_TIME_CONSTANT_S = (0.05, 0.2)
IDENTIFY_THRUST_SCALE = (0.9, 1.1)
IDENTIFY_RTT_P99_MAX_MS = 20.0
IDENTIFY_RMS_RATIO, IDENTIFY_RMS_JITTER_M = 1.05, 0.005


def identify(a, b):
    """RUN_A flown with the generic model (its identify.json: the fit), RUN_B with the identified one:
    the fit converged, lowered the 10-step prediction error of vx, vy, found plausible parameters, and
    RUN_B tracks no worse than RUN_A (+ 5 mm), both on a healthy host (RTT p99 <= 20 ms)."""
    fit = load_json(f"{a}/identify.json")
    v = stalls.Verdict(echo=False)
    statement(v, fit["solver"]["usable"], "fit usable: " + fit["solver"]["report"])
    for ch in ("vx_mps", "vy_mps"):
        before = fit["residual_rms"]["horizon"]["before"][ch]
        after = fit["residual_rms"]["horizon"]["after"][ch]
        statement(v, after < before, f"{ch} 10-step prediction RMS {before:.5f} -> {after:.5f}")
    for name, p in fit["parameters"].items():
        print(f"       {p['key']:32s} {p['initial']:9.4f} -> {p['identified']:9.4f} (+- {p['stddev']:.2g})")
    lo, hi = IDENTIFY_GAIN
    for name in ("roll_gain", "pitch_gain"):
        statement(v, lo <= fit["parameters"][name]["identified"] <= hi, f"{name} within [{lo}, {hi}]")
    lo, hi = IDENTIFY_TIME_CONSTANT_S
    for name in ("roll_time_constant_s", "pitch_time_constant_s"):
        statement(v, lo <= fit["parameters"][name]["identified"] <= hi, f"{name} within [{lo}, {hi}] s")
    lo, hi = IDENTIFY_THRUST_SCALE
    statement(v, lo <= fit["parameters"]["thrust_scale"]["identified"] <= hi, f"thrust_scale within [{lo}, {hi}]")
    sa, sb = load_json(f"{a}/summary.json"), load_json(f"{b}/summary.json")
    # Tracking of a real-time loop on a loaded host is dominated by late plans: compare only healthy runs.
    for name, s in (("default", sa), ("identified", sb)):
        p99 = s["timing"]["rtt_ms"]["p99"]
        statement(v, p99 <= IDENTIFY_RTT_P99_MAX_MS, f"{name} run: RTT p99 {p99:.1f} ms <= {IDENTIFY_RTT_P99_MAX_MS:g} "
                  "(else the host is overloaded and the comparison is void)")
    ra, rb = sa["tracking"], sb["tracking"]
    ea, eb = ra["rms_error_after_ramp_m"], rb["rms_error_after_ramp_m"]
    statement(v, ra["samples"] > 0 and rb["samples"] > 0, f"tracking samples {ra['samples']}, {rb['samples']}")
    statement(v, eb <= IDENTIFY_RMS_RATIO * ea + IDENTIFY_RMS_JITTER_M,
              f"RMS tracking error after ramp: default {ea:.4f} m, identified {eb:.4f} m "
              f"(<= {IDENTIFY_RMS_RATIO:g} x + {IDENTIFY_RMS_JITTER_M * 1e3:g} mm)")
    return v.code()


# ---------------------------------------------------------------------------------------------------
# The ablation modes (test/integration/ablation.sh: four flights in RUN/<mode>)
# ---------------------------------------------------------------------------------------------------
def flight_rows(run, flight, name):
    with open(os.path.join(run, flight, name)) as f:
        return list(csv.DictReader(f))


def step0_share(run, flight):
    """Share of relay outputs in NOMINAL (after the first 3 s, 1-8 ms after the newest plan arrived)
    equal, in roll and pitch, to step 0 of one of the two newest plans received before the tick (the
    recorder hears them from the same link writer as the relay, within a millisecond); and their count."""
    cmds = sorted((float(r["t_s"]), float(r["roll0_rad"]), float(r["pitch0_rad"]))
                  for r in flight_rows(run, flight, "command.csv"))
    t_cmd = [c[0] for c in cmds]
    status = [(float(r["t_s"]), r["state"]) for r in flight_rows(run, flight, "relay_status.csv")]
    t_status = [s[0] for s in status]
    t_first = next(t for t, s in status if s == "NOMINAL")
    n = hit = 0
    ages = []
    for r in flight_rows(run, flight, "attitude_command.csv"):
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


def ablation(run):
    """edge-nocomp: no delay compensation and step 0 played; timed-nocomp and edge-comp: the positive
    controls of those two checks; onboard: no emulated link."""
    v = stalls.Verdict()

    def summary(flight):
        return load_json(os.path.join(run, flight, "summary.json"))

    def delay_comp(flight):
        return [float(r["delay_comp_s"]) for r in flight_rows(run, flight, "command.csv")]

    def plan(flight):
        with open(os.path.join(run, flight, "launch.plan.txt")) as f:
            return f.read()

    print("edge-nocomp: compensation off end to end")
    d = delay_comp("edge-nocomp")
    v.check("commands recorded", len(d), len(d) > 500, "> 500")
    v.check("largest delay compensation of any command [s]", max(d), max(d) == 0.0, "== 0: the MPC predicted nothing")
    rtt = summary("edge-nocomp")["timing"]["rtt_ms"]["median"]
    v.check("RTT median [ms]", round(rtt, 1), rtt >= 80, ">= 80: the 40 + 40 ms link is in the loop")
    share, n = step0_share(run, "edge-nocomp")
    v.check(f"relay outputs that are step 0 of the newest plan (of {n})", round(share, 3), n > 200 and share >= 0.95,
            "n > 200, >= 0.95")
    print("timed-nocomp (positive control of the playback check)")
    share_t, n_t = step0_share(run, "timed-nocomp")
    v.check(f"relay outputs that are step 0 of the newest plan (of {n_t})", round(share_t, 3), n_t > 200 and share_t <= 0.2,
            "<= 0.2: timed playback plays step ~RTT/dt")
    print("edge-comp (positive control of the MPC check)")
    dc = delay_comp("edge-comp")
    rtt_c = summary("edge-comp")["timing"]["rtt_ms"]["median"]
    med = statistics.median(dc) * 1e3
    v.check("median delay compensation [ms]", round(med, 1), abs(med - rtt_c) < 15 and med > 60,
            f"within 15 ms of the RTT median {rtt_c:.1f} ms")
    print("onboard: no emulated link")
    onboard_plan = plan("onboard")
    v.check("edgefly-link-emulator in the onboard launch plan", "edgefly-link-emulator" in onboard_plan,
            "edgefly-link-emulator" not in onboard_plan, "absent")
    link_json = os.path.exists(os.path.join(run, "onboard", "link_emulator.json"))
    v.check("link_emulator.json written", link_json, not link_json, "absent")
    edge_plan = plan("edge-nocomp")
    v.check("positive control: edgefly-link-emulator in the edge launch plan", "edgefly-link-emulator" in edge_plan,
            "edgefly-link-emulator" in edge_plan, "present")
    rtt_o = summary("onboard")["timing"]["rtt_ms"]["median"]
    v.check("onboard RTT median [ms]", round(rtt_o, 2), rtt_o < 5, "< 5: loopback, no emulated delay")
    failures = [c.name for c in v.failed()]
    if failures:
        print("FAIL: " + ", ".join(failures))
        return 1
    print("ablation modes: all checks passed")
    return 0


# ---------------------------------------------------------------------------------------------------
# Set-up steps and tables (no verdict)
# ---------------------------------------------------------------------------------------------------
def strip_key(src, dst, key):
    """Writes the YAML file src without its top-level key to dst (order kept); a file without the key
    means the caller's premise changed: exit 1."""
    import yaml
    with open(src) as f:
        c = yaml.safe_load(f)
    if key not in c:
        print(f"{src} has no {key} block: this test's premise changed", file=sys.stderr)
        return 1
    del c[key]
    with open(dst, "w") as f:
        yaml.safe_dump(c, f, sort_keys=False)
    return 0


def mcap_overhead_row(run, mode, t0, c0, t1, c1, tck):
    """One flight of test/ecosystem/mcap_overhead.sh as a JSON line: its summary's RTT and CPU figures,
    the recorder's CPU from /proc samples (utime + stime ticks c0, c1 at wall times t0, t1), the size of
    flight.mcap, the host's load now."""
    s = load_json(f"{run}/summary.json")
    rec = 100.0 * (float(c1) - float(c0)) / float(tck) / (float(t1) - float(t0))
    mcap = os.path.getsize(f"{run}/flight.mcap") if os.path.exists(f"{run}/flight.mcap") else 0
    with open("/proc/loadavg") as f:
        load = float(f.read().split()[0])
    print(json.dumps({"run": run, "mcap": mode == "true", "rtt_median_ms": s["timing"]["rtt_ms"]["median"],
                      "rtt_p99_ms": s["timing"]["rtt_ms"]["p99"], "mpc_cpu_pct": s["cpu"]["edgefly-mpc"]["total_pct"],
                      "recorder_cpu_pct": rec, "mcap_bytes": mcap, "duration_s": s["duration_s"],
                      "host_cpu_pct": s["cpu"]["host"]["total_pct"], "loadavg_1min": load}))
    return 0


def mcap_overhead_medians(out, lines):
    """The medians per mode (MCAP on / off) of mcap_overhead_row's lines; writes them with the rows to out."""
    rows = [json.loads(line) for line in lines if line.strip()]
    med = {}
    for on in (True, False):
        r = [x for x in rows if x["mcap"] == on]
        m = {k: statistics.median(x[k] for x in r)
             for k in ("rtt_median_ms", "rtt_p99_ms", "mpc_cpu_pct", "recorder_cpu_pct", "mcap_bytes")}
        m["flights"] = len(r)
        med["on" if on else "off"] = m
    with open(out, "w") as f:
        json.dump({"flights": rows, "median": med}, f, indent=2)
    print("medians over %d alternating pairs (%s):" % (med["on"]["flights"], out))
    print("  %-10s %14s %11s %10s %15s %15s" % ("", "RTT median ms", "RTT p99 ms", "MPC CPU %", "recorder CPU %",
                                               "flight.mcap MB"))
    for k in ("on", "off"):
        x = med[k]
        print("  mcap %-5s %14.3f %11.3f %10.2f %15.2f %15.2f" % (k, x["rtt_median_ms"], x["rtt_p99_ms"], x["mpc_cpu_pct"],
                                                              x["recorder_cpu_pct"], x["mcap_bytes"] / 1e6))
    return 0


def compare_bare(out, runs):
    """One row per NAME=SUMMARY: RTT, solve time, the MPC's CPU (bare: the MPC process, recorder.yaml's
    cpu.processes; docker: the MPC container's cgroup, cpu.mpc), host CPU, tracking, final state;
    printed as a table and written to out as a JSON list."""
    rows = []
    for arg in runs:
        name, path = arg.split("=", 1)
        s = load_json(path)
        cpu = s.get("cpu", {})
        src = cpu.get("mpc") if cpu.get("mpc", {}).get("samples") else cpu.get("edgefly-mpc", {})
        t = s["timing"]
        rows.append({"run": name, "rtt_median_ms": t["rtt_ms"]["median"], "rtt_p99_ms": t["rtt_ms"]["p99"],
                     "rtt_count": t["rtt_ms"]["count"], "solve_median_ms": t["solve_ms"]["median"],
                     "mpc_us_pct": src.get("us_pct"), "mpc_sy_pct": src.get("sy_pct"),
                     "mpc_cpu_source": src.get("kind"), "host_total_pct": cpu.get("host", {}).get("total_pct"),
                     "rms_after_ramp_m": s["tracking"]["rms_error_after_ramp_m"],
                     "final_state": s["relay"]["final_state"], "summary": path})
    fmt = "{:<11} {:>9} {:>9} {:>7} {:>10} {:>8} {:>8} {:>8} {:>9} {:>8}"
    print(fmt.format("run", "rtt_med", "rtt_p99", "n", "solve_med", "mpc_us%", "mpc_sy%", "host%", "rms_m", "final"))

    def f(v, d=3):
        return "-" if v is None else ("%.*f" % (d, v) if isinstance(v, float) else str(v))

    for r in rows:
        print(fmt.format(r["run"], f(r["rtt_median_ms"]), f(r["rtt_p99_ms"]), r["rtt_count"], f(r["solve_median_ms"]),
                         f(r["mpc_us_pct"], 1), f(r["mpc_sy_pct"], 1), f(r["host_total_pct"], 0),
                         f(r["rms_after_ramp_m"]), r["final_state"]))
    with open(out, "w") as fo:
        json.dump(rows, fo, indent=2)
    print("compare.json:", out)
    return 0


def flatten(path):
    """summary.json as one "dotted.key<TAB>value" line per leaf (lists as JSON, the rest as Python's str)."""
    def walk(p, v):
        if isinstance(v, dict):
            for k, x in v.items():
                walk(p + [k], x)
        else:
            print(".".join(p) + "\t" + (json.dumps(v) if isinstance(v, list) else str(v)))
    walk([], load_json(path))
    return 0


# ---------------------------------------------------------------------------------------------------
# The command line
# ---------------------------------------------------------------------------------------------------
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("realistic-link", help="link_emulator.json of the realistic WiFi, tracking on the exact state")
    p.add_argument("run")
    p = sub.add_parser("identify", help="the identified model (RUN_B) against the generic one (RUN_A)")
    p.add_argument("run_a")
    p.add_argument("run_b")
    p = sub.add_parser("ablation", help="the ablation modes' flights under RUN")
    p.add_argument("run")
    p = sub.add_parser("strip-key", help="copy a YAML file without a top-level key it must have")
    p.add_argument("src")
    p.add_argument("dst")
    p.add_argument("key")
    p = sub.add_parser("mcap-overhead-row", help="one flight's JSON row")
    for name in ("run", "mode", "t0", "c0", "t1", "c1", "tck"):
        p.add_argument(name)
    p = sub.add_parser("mcap-overhead-medians", help="medians per mode of the rows on stdin, written to OUT")
    p.add_argument("out")
    p = sub.add_parser("compare-bare", help="the bare-vs-docker table, written to OUT")
    p.add_argument("out")
    p.add_argument("runs", nargs="*", metavar="NAME=SUMMARY")
    p = sub.add_parser("flatten", help="summary.json as dotted.key<TAB>value lines")
    p.add_argument("summary")
    p = sub.add_parser("mpc-feedback", help="the relay's applied-input feedback reached edgefly-mpc (its log)")
    p.add_argument("log")
    a = ap.parse_args(argv)

    if a.cmd == "realistic-link":
        return realistic_link(a.run)
    if a.cmd == "identify":
        return identify(a.run_a, a.run_b)
    if a.cmd == "ablation":
        return ablation(a.run)
    if a.cmd == "strip-key":
        return strip_key(a.src, a.dst, a.key)
    if a.cmd == "mcap-overhead-row":
        return mcap_overhead_row(a.run, a.mode, a.t0, a.c0, a.t1, a.c1, a.tck)
    if a.cmd == "mcap-overhead-medians":
        return mcap_overhead_medians(a.out, sys.stdin)
    if a.cmd == "compare-bare":
        return compare_bare(a.out, a.runs)
    if a.cmd == "mpc-feedback":
        return mpc_feedback(a.log)
    return flatten(a.summary)


if __name__ == "__main__":
    sys.exit(main())
