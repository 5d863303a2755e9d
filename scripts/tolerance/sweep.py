#!/usr/bin/env python3
"""The latency-tolerance sweep behind scripts/bench-tolerance (run that: it sets up, builds, and sets
PATH and the DDS interfaces). Every point is a real closed-loop flight of the separate executables
(edgefly-launch with bringup/launch/wifi.launch.yaml, or loopback.launch.yaml for onboard), on the
realistic profile with the point's link and the seed's wind, noise and link draws written into a
profile folder of its own (the realistic overlay plus the point's keys, bringup/profiles/README.md).

Modes, on the same seeds:
  onboard      the MPC on the robot's side over loopback, no emulated link (once per seed: the link
               does not touch it); the reference every edge result is judged against
  edge-comp    through the link emulator, delay compensation on, relay playback timed
  edge-nocomp  through the link emulator, delay.compensation=false and playback=on_arrival
"""
import argparse
import copy
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "test", "tools"))
import stalls  # noqa: E402  the host-stall monitor's file reader (test/tools/stalls.py)
PROFILE = os.path.join(ROOT, "bringup", "profiles", "realistic")
COMPONENTS = ["command_relay", "link_emulator", "mpc", "recorder", "reference_generator", "state_publisher"]
STALL_MS = 2.0           # a host stall worth naming beside a flight: an oversleep of the monitor's 1 ms sleep over 2 ms
TOLERANCE_M = 0.7        # the paper's tolerance on the Euclidean error
PAPER_RTT_MS = 47.9      # the paper's measured mean RTT (Docker over WiFi)
PAPER_UP_MS, PAPER_DOWN_MS = 14.2, 17.6  # the paper's mean one-way delays
BURST_EXIT_PCT = 20.0    # loss axis: Gilbert-Elliott bursts of 1 / 0.2 = 5 samples on average
BASE_JITTER_MS = 3.0     # the paper-delay points' lognormal jitter (bringup/uav1/link_emulator.yaml)

MODES = {
    "onboard": {"launch": "loopback", "vars": []},
    "edge-comp": {"launch": "wifi", "vars": ["MPC_EXTRA=delay.compensation=true", "RELAY_EXTRA=playback=timed"]},
    "edge-nocomp": {"launch": "wifi", "vars": ["MPC_EXTRA=delay.compensation=false", "RELAY_EXTRA=playback=on_arrival"]},
}
EDGE_MODES = ["edge-comp", "edge-nocomp"]


def direction(delay_ms, jitter_ms=0.0, loss_pct=0.0):
    """One direction of a sweep link: delay, lognormal jitter (constant when 0), burst loss, no tail."""
    d = {"delay_ms": delay_ms, "jitter_ms": jitter_ms, "distribution": "lognormal" if jitter_ms > 0 else "constant",
         "tail_pct": 0.0, "loss_pct": 0.0, "burst_enter_pct": 0.0, "burst_exit_pct": BURST_EXIT_PCT}
    if loss_pct > 0:
        # Stationary share of the burst state e / (e + x) = loss  ->  e = x loss / (1 - loss).
        p = loss_pct / 100.0
        d["burst_enter_pct"] = BURST_EXIT_PCT * p / (1.0 - p)
    return d


def link(up, down):
    return {"uplink": up, "downlink": down, "outages": {"per_min": 0.0}}


class Point:
    def __init__(self, key, label, overlay):
        self.key, self.label, self.overlay = key, label, overlay  # overlay: link_emulator keys, or None


def points(quick):
    """The sweep's link points, and each axis as a list of (x, point key)."""
    delays = [0, 20, 80, 160] if quick else [0, 5, 10, 20, 40, 80, 160]
    losses = [0, 20] if quick else [0, 5, 10, 20, 30]
    jitters = [] if quick else [0, BASE_JITTER_MS, 10, 20]
    pts = {}
    for d in delays:
        pts[f"delay{d}"] = Point(f"delay{d}", f"{d} ms each way, constant", link(direction(d), direction(d)))
    base = link(direction(PAPER_UP_MS, BASE_JITTER_MS), direction(PAPER_DOWN_MS, BASE_JITTER_MS))
    pts["base"] = Point("base", f"paper delays {PAPER_UP_MS}/{PAPER_DOWN_MS} ms, {BASE_JITTER_MS:g} ms jitter", base)
    for p in losses:
        if p:
            pts[f"loss{p}"] = Point(f"loss{p}", f"paper delays, {p} % loss in bursts",
                                    link(direction(PAPER_UP_MS, BASE_JITTER_MS, p), direction(PAPER_DOWN_MS, BASE_JITTER_MS, p)))
    for j in jitters:
        if j != BASE_JITTER_MS:
            pts[f"jitter{j:g}"] = Point(f"jitter{j:g}", f"paper delays, {j:g} ms lognormal jitter",
                                        link(direction(PAPER_UP_MS, j), direction(PAPER_DOWN_MS, j)))
    pts["wifi"] = Point("wifi", "realistic WiFi (the profile's link)", None)
    axes = {
        "delay": [(d, f"delay{d}") for d in delays],
        "loss": [(p, "base" if p == 0 else f"loss{p}") for p in losses],
        "jitter": [(j, "base" if j == BASE_JITTER_MS else f"jitter{j:g}") for j in jitters],
        "wifi": [(0, "wifi")],
    }
    return pts, axes


def merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def dotted(pairs):
    """--mpc KEY=VALUE words as a nested overlay: solver_options.scheme=rti -> {solver_options: {scheme: rti}}
    (the value read as YAML, so numbers and booleans keep their type)."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            sys.exit(f"bench-tolerance: --mpc '{pair}': want KEY=VALUE, e.g. solver_options.scheme=rti")
        node = out
        *parents, leaf = key.split(".")
        for k in parents:
            node = node.setdefault(k, {})
        node[leaf] = yaml.safe_load(value)
    return out


def write_profile(folder, seed, point, duration_cfg, mpc_overlay=None):
    """The realistic overlay with the seed's draws and the point's link, one file per component."""
    os.makedirs(folder, exist_ok=True)
    for c in COMPONENTS:
        with open(os.path.join(PROFILE, f"{c}.yaml")) as f:
            cfg = yaml.safe_load(f) or {}
        if c == "state_publisher":
            cfg = merge(cfg, {"sim": {"wind": {"seed": seed}, "noise": {"seed": 100 + seed}}})
        if c == "link_emulator":
            cfg = merge(cfg, point.overlay or {})
            cfg["seed"] = seed
        if c == "recorder":
            cfg = merge(cfg, duration_cfg)
        if c == "mpc" and mpc_overlay:
            cfg = merge(cfg, mpc_overlay)
        with open(os.path.join(folder, f"{c}.yaml"), "w") as f:
            f.write(f"# generated by scripts/bench-tolerance: bringup/profiles/realistic/{c}.yaml, seed {seed}, "
                    f"point '{point.label}'\n")
            yaml.safe_dump(cfg, f, sort_keys=False)


def time_in_states(run):
    """Seconds in each relay state from relay/status (20 Hz), from the first NOMINAL on."""
    path = os.path.join(run, "relay_status.csv")
    out = {"COAST": 0.0, "FALLBACK": 0.0, "LAND": 0.0, "NOMINAL": 0.0}
    try:
        rows = list(csv.DictReader(open(path)))
    except OSError:
        return None
    started = False
    for a, b in zip(rows, rows[1:]):
        started = started or a["state"] == "NOMINAL"
        if started and a["state"] in out:
            out[a["state"]] += float(b["t_s"]) - float(a["t_s"])
    return out


def host_stalls(run):
    """The host stalls edgefly-stall-monitor measured beside the flight (over STALL_MS): count, longest
    and their sum [ms], or None without a complete monitor file (then nothing is known, not "no stall")."""
    path = os.path.join(run, "stall-monitor.jsonl")
    if not os.path.exists(path):
        return None
    mon = stalls.Monitor(path)
    if mon.end is None:
        return None
    big = [st.length_ms for st in mon.stalls if st.length_ms >= STALL_MS]
    return {"count": len(big), "longest_ms": max(big, default=0.0), "total_ms": sum(big)}


def flight_metrics(run):
    try:
        s = json.load(open(os.path.join(run, "summary.json")))
    except (OSError, ValueError):
        return None
    tr, tm = s["tracking"], s["timing"]
    m = {
        "rms_m": tr.get("rms_error_after_ramp_m"), "max_m": tr.get("max_error_after_ramp_m"),
        "samples": tr.get("samples_after_ramp"), "scored_on": tr.get("odometry_topic", "odometry"),
        "rtt_median_ms": tm["rtt_ms"].get("median"), "rtt_p99_ms": tm["rtt_ms"].get("p99"),
        "solve_p99_ms": tm["solve_ms"].get("p99"), "solve_max_ms": tm["solve_ms"].get("max"),
        "solve_median_ms": tm["solve_ms"].get("median"), "iterations_mean": s["mpc"].get("iterations_mean"),
        "chain": tm.get("complete_chain_fraction"), "states": s["relay"]["state_sequence"],
        "accepted": s["relay"].get("accepted"), "rejected": s["relay"].get("rejected"),
    }
    m["state_s"] = time_in_states(run)
    m["stalls"] = host_stalls(run)
    try:
        ln = json.load(open(os.path.join(run, "link_emulator.json")))
        up, down = ln["uplink"], ln["downlink"]
        m["link"] = {"up_lost_pct": 100.0 * up["lost"] / max(1, up["lost"] + up["forwarded"]),
                     "down_lost_pct": 100.0 * down["lost"] / max(1, down["lost"] + down["forwarded"]),
                     "outages": ln.get("random_outages", {}).get("started"),
                     "up_odometry_ms": up["topics"]["odometry"], "down_command_ms": down["topics"]["mpc/command"]}
    except (OSError, ValueError, KeyError):
        m["link"] = None
    return m


def fly(bench, flight, mode, cfg_dir, duration, trajectory, log):
    launch = os.path.join(ROOT, "bringup", "launch", MODES[mode]["launch"] + ".launch.yaml")
    cmd = ["edgefly-launch", launch, "--color", "never", "--var", f"DURATION={duration}", "--var",
           f"TRAJECTORY={trajectory}", "--var", f"RUN_NAME={bench}/{flight}", "--var", f"PROFILE_CFG={cfg_dir}"]
    for v in MODES[mode]["vars"]:
        cmd += ["--var", v]
    run = os.path.join(ROOT, "runs", bench, flight)
    os.makedirs(run, exist_ok=True)
    # The host-stall monitor beside the flight (as scripts/bench-loop): a point flown through a stall says so.
    with open(log + ".stall-monitor", "w") as mlog:
        monitor = subprocess.Popen(["edgefly-stall-monitor", "--out", os.path.join(run, "stall-monitor.jsonl"),
                                    "--duration-s", str(int(duration + 150))], stdout=mlog, stderr=subprocess.STDOUT)
    try:
        with open(log, "w") as out:
            try:
                rc = subprocess.run(cmd, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT, timeout=duration + 90).returncode
            except subprocess.TimeoutExpired:
                rc = -1
    finally:
        monitor.terminate()
        monitor.wait(timeout=10)
    return rc


def fmt(v, digits=3):
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def agg(values):
    vals = [v for v in values if v is not None]
    if not vals:
        return {"mean": None, "min": None, "max": None, "n": 0}
    return {"mean": statistics.fmean(vals), "min": min(vals), "max": max(vals), "n": len(vals)}


def main():
    ap = argparse.ArgumentParser(description="latency-tolerance sweep (see scripts/bench-tolerance)")
    ap.add_argument("--quick", action="store_true", help="1 seed, 4 delays, 2 losses, no jitter axis: 15 flights (~4.5 min)")
    ap.add_argument("--seeds", type=int, help="seeds per point (default 2; --quick 1)")
    ap.add_argument("--duration", type=float, help="recorder duration of each flight [s] (default 15; --quick 14)")
    ap.add_argument("--trajectory", default="circle", help="reference (default circle: 5 s, 2 m, 15-21 deg of tilt)")
    ap.add_argument("--mpc", action="append", default=[], metavar="KEY=VALUE",
                    help="one more MPC key for every flight (repeatable), e.g. solver_options.scheme=rti")
    ap.add_argument("--points", help="fly only these link points (comma-separated keys, e.g. base,wifi,delay40; "
                                     "default all of the size)")
    ap.add_argument("--figures", help="keep the table, curves and summaries here (default size: docs/figures/tolerance)")
    a = ap.parse_args()
    seeds = list(range(1, 1 + (a.seeds or (1 if a.quick else 2))))
    duration = a.duration or (14.0 if a.quick else 15.0)
    figures = a.figures or (None if a.quick else os.path.join(ROOT, "docs", "figures", "tolerance"))
    pts, axes = points(a.quick)
    all_pts = dict(pts)  # onboard flies with the "wifi" point's profile folder (its link is not used)
    if a.points:
        keep_keys = a.points.split(",")
        unknown = [k for k in keep_keys if k not in pts]
        if unknown:
            sys.exit(f"bench-tolerance: --points: no point {', '.join(unknown)} at this size (points: {', '.join(pts)})")
        pts = {k: p for k, p in pts.items() if k in keep_keys}
        axes = {ax: [(x, k) for x, k in v if k in pts] for ax, v in axes.items()}
    if a.points or a.mpc:
        figures = a.figures  # a subset or another MPC is not the default-size sweep: keep it only where asked
    mpc_overlay = dotted(a.mpc)
    bench = "tolerance-" + time.strftime("%Y%m%d-%H%M%S")
    out_dir = os.path.join(ROOT, "runs", bench)
    os.makedirs(out_dir, exist_ok=True)
    # Short flights: the reference ramps in over 5 s (the profile's), the score starts 6 s after the first reference.
    duration_cfg = {}
    plan = []  # (seed, point key, mode)
    for seed in seeds:
        plan.append((seed, "wifi", "onboard"))  # the link does not touch onboard: its profile is the seed's
        for key in pts:
            for mode in EDGE_MODES:
                plan.append((seed, key, mode))
    print(f"bench-tolerance: {len(plan)} flights of {duration:g} s ({len(seeds)} seeds x ({len(pts)} link points x "
          f"{len(EDGE_MODES)} edge modes + onboard)), trajectory {a.trajectory}"
          + (f", MPC {' '.join(a.mpc)}" if a.mpc else "") + f"; runs/{bench}", flush=True)
    results = []
    t0 = time.monotonic()
    for i, (seed, key, mode) in enumerate(plan):
        point = all_pts[key]
        flight = f"s{seed}-{key}-{mode}"
        cfg_dir = os.path.join(out_dir, "profiles", f"s{seed}-{key}")
        if not os.path.isdir(cfg_dir):
            write_profile(cfg_dir, seed, point, duration_cfg, mpc_overlay)
        f0 = time.monotonic()
        rc = fly(bench, flight, mode, cfg_dir, duration, a.trajectory, os.path.join(out_dir, flight + ".log"))
        m = flight_metrics(os.path.join(out_dir, flight))
        if rc != 0 or m is None:  # one retry: a launch that failed is not a data point
            print(f"bench-tolerance: {flight} failed (launch exit {rc}); flying it once more", flush=True)
            shutil.rmtree(os.path.join(out_dir, flight), ignore_errors=True)
            rc = fly(bench, flight, mode, cfg_dir, duration, a.trajectory, os.path.join(out_dir, flight + ".log"))
            m = flight_metrics(os.path.join(out_dir, flight))
        results.append({"seed": seed, "point": key, "mode": mode, "flight": flight, "rc": rc, "metrics": m})
        done = time.monotonic() - t0
        eta = done / (i + 1) * (len(plan) - i - 1)
        summary = "FAILED" if m is None else (f"RMS {fmt(m['rms_m'])} m, max {fmt(m['max_m'])} m, RTT median "
                                              f"{fmt(m['rtt_median_ms'], 1)} ms, solve p99 {fmt(m['solve_p99_ms'])} ms, "
                                              f"COAST {fmt((m['state_s'] or {}).get('COAST'), 2)} s, host stalls "
                                              + ("unmeasured" if m["stalls"] is None else
                                                 f"{m['stalls']['count']} (longest {m['stalls']['longest_ms']:.1f} ms)"))
        print(f"bench-tolerance: flight {i + 1}/{len(plan)} {flight} ({point.label if mode != 'onboard' else 'no link'}) "
              f"{time.monotonic() - f0:.0f} s: {summary}; ETA {eta / 60:.1f} min", flush=True)
    elapsed = time.monotonic() - t0
    report = analyse(results, pts, axes, seeds, duration, a.trajectory, elapsed, bench)
    json.dump(report, open(os.path.join(out_dir, "results.json"), "w"), indent=2)
    table = render(report)
    open(os.path.join(out_dir, "tolerance.md"), "w").write(table)
    print(table)
    plot(report, out_dir)
    if figures:
        keep(out_dir, figures, results)
        print(f"bench-tolerance: table, curves, results.json and the flights' summaries kept in {os.path.relpath(figures, ROOT)}")
    print(f"bench-tolerance: {len(plan)} flights in {elapsed / 60:.1f} min; runs/{bench}")
    return 0


def analyse(results, pts, axes, seeds, duration, trajectory, elapsed, bench):
    by = {}
    for r in results:
        by[(r["point"], r["mode"], r["seed"])] = r["metrics"]
    onboard = {s: by.get(("wifi", "onboard", s)) for s in seeds}

    def cell(point, mode):
        ms = [onboard[s] if mode == "onboard" else by.get((point, mode, s)) for s in seeds]
        ok = [m for m in ms if m]
        st = [m["state_s"] or {} for m in ok]
        return {
            "flights": len(ok), "failed": len(ms) - len(ok),
            "rms_m": agg([m["rms_m"] for m in ok]), "max_m": agg([m["max_m"] for m in ok]),
            "rtt_median_ms": agg([m["rtt_median_ms"] for m in ok]), "solve_p99_ms": agg([m["solve_p99_ms"] for m in ok]),
            "solve_max_ms": agg([m["solve_max_ms"] for m in ok]), "iterations_mean": agg([m["iterations_mean"] for m in ok]),
            "coast_s": agg([x.get("COAST") for x in st]), "fallback_s": agg([x.get("FALLBACK", 0) + x.get("LAND", 0) for x in st]),
            "chain": agg([m["chain"] for m in ok]),
            "stalls_longest_ms": agg([(m.get("stalls") or {}).get("longest_ms") for m in ok]),
            "stalls_count": agg([(m.get("stalls") or {}).get("count") for m in ok]),
            "per_seed_rms_m": [m["rms_m"] if m else None for m in ms],
            "per_seed_max_m": [m["max_m"] if m else None for m in ms],
        }

    table = {}
    for key in pts:
        table[key] = {mode: cell(key, mode) for mode in ["onboard"] + EDGE_MODES}
    # Where each mode leaves the tolerance along the delay axis: first delay whose seed-mean max error
    # exceeds 0.7 m, with a linear interpolation between it and the point before.
    leaves = {}
    for mode in ["onboard"] + EDGE_MODES:
        prev = None
        leaves[mode] = None
        for x, key in axes["delay"]:
            v = table[key][mode]["max_m"]["mean"]
            if v is not None and v > TOLERANCE_M:
                est = x if prev is None or prev[1] is None else prev[0] + (TOLERANCE_M - prev[1]) * (x - prev[0]) / (v - prev[1])
                leaves[mode] = {"first_delay_ms": x, "interpolated_ms": est, "max_m": v}
                break
            prev = (x, v)
    # Compensation against none, at every delay of 20 ms and more, per seed and on the mean.
    verdict = []
    for x, key in axes["delay"]:
        if x < 20:
            continue
        c, n = table[key]["edge-comp"], table[key]["edge-nocomp"]
        seeds_ok = [a is not None and b is not None and a < b for a, b in zip(c["per_seed_rms_m"], n["per_seed_rms_m"])]
        verdict.append({"delay_ms": x, "comp_rms_m": c["rms_m"]["mean"], "nocomp_rms_m": n["rms_m"]["mean"],
                        "comp_max_m": c["max_m"]["mean"], "nocomp_max_m": n["max_m"]["mean"],
                        "comp_better_rms": (c["rms_m"]["mean"] or math.inf) < (n["rms_m"]["mean"] or math.inf),
                        "comp_better_every_seed": all(seeds_ok)})
    return {"bench": bench, "seeds": seeds, "flight_duration_s": duration, "trajectory": trajectory,
            "elapsed_s": elapsed, "points": {k: p.label for k, p in pts.items()},
            "axes": {k: [[x, key] for x, key in v] for k, v in axes.items()}, "table": table, "leaves_tolerance": leaves,
            "compensation_vs_none": verdict, "tolerance_m": TOLERANCE_M, "paper_rtt_ms": PAPER_RTT_MS}


def spread(a, digits=3):
    if a["mean"] is None:
        return "n/a"
    if a["n"] < 2:
        return fmt(a["mean"], digits)
    return f"{fmt(a['mean'], digits)} ({fmt(a['min'], digits)}–{fmt(a['max'], digits)})"


def render(rep):
    seeds = rep["seeds"]
    lines = [f"Tolerance sweep {rep['bench']}: {len(seeds)} seed(s) per point, {rep['flight_duration_s']:g} s flights "
             f"({rep['trajectory']}, realistic profile), {rep['elapsed_s'] / 60:.1f} min. Cells: mean over seeds "
             f"(min–max across seeds). Errors after the ramp-in, on the true state. Host stalls: the longest "
             f"oversleep edgefly-stall-monitor measured beside the flight (n/a: no monitor file).", ""]
    head = ("| link | mode | RMS error [m] | max error [m] | RTT median [ms] | COAST [s] | FALLBACK+LAND [s] | "
            "solve p99 [ms] | solve max [ms] | SQP iterations | longest host stall [ms] |")
    for axis, title in [("delay", "One-way delay (constant, no loss)"), ("loss", "Loss in bursts (paper delays, 3 ms jitter)"),
                        ("jitter", "Jitter (paper delays, lognormal, no loss)"), ("wifi", "The realistic WiFi link")]:
        if not rep["axes"][axis]:
            continue
        lines += [f"**{title}**", "", head, "|---|---|---|---|---|---|---|---|---|---|---|"]
        shown_onboard = False
        for x, key in rep["axes"][axis]:
            for mode in ["onboard"] + EDGE_MODES:
                if mode == "onboard" and shown_onboard:
                    continue
                c = rep["table"][key][mode]
                lines.append(f"| {rep['points'][key] if mode != 'onboard' else 'none (loopback)'} | {mode} | "
                             f"{spread(c['rms_m'])} | {spread(c['max_m'])} | {spread(c['rtt_median_ms'], 1)} | "
                             f"{spread(c['coast_s'], 2)} | {spread(c['fallback_s'], 2)} | {spread(c['solve_p99_ms'])} | "
                             f"{spread(c['solve_max_ms'])} | {spread(c['iterations_mean'], 2)} | "
                             f"{spread(c['stalls_longest_ms'], 1)} |"
                             + (f" {c['failed']} failed" if c["failed"] else ""))
                shown_onboard = shown_onboard or mode == "onboard"
        lines.append("")
    lines.append(f"Leaves the paper's {rep['tolerance_m']} m tolerance (seed-mean max error) along the delay axis:")
    for mode, v in rep["leaves_tolerance"].items():
        lines.append(f"- {mode}: " + ("not within the swept delays" if v is None else
                                      f"at {v['first_delay_ms']} ms one way (max {v['max_m']:.2f} m; interpolated "
                                      f"crossing ~{v['interpolated_ms']:.0f} ms)"))
    lines.append("")
    lines.append("Compensation against none (RMS, seed mean; and whether it holds on every seed):")
    for v in rep["compensation_vs_none"]:
        lines.append(f"- {v['delay_ms']} ms: compensated {fmt(v['comp_rms_m'])} m vs uncompensated "
                     f"{fmt(v['nocomp_rms_m'])} m: {'better' if v['comp_better_rms'] else 'NOT better'}"
                     f"{'' if v['comp_better_every_seed'] else ' (not on every seed)'}")
    return "\n".join(lines) + "\n"


def plot(rep, out_dir):
    if not shutil.which("gnuplot"):
        print("bench-tolerance: gnuplot not found (scripts/setup --tools); no curves", file=sys.stderr)
        return
    styles = {"onboard": "lc rgb '#2ca02c'", "edge-comp": "lc rgb '#1f77b4'", "edge-nocomp": "lc rgb '#d62728'"}
    for axis, xlabel in [("delay", "one-way delay [ms] (constant, both directions)"),
                         ("loss", "loss [%] (Gilbert-Elliott bursts of 5 samples; paper delays)"),
                         ("jitter", "lognormal jitter std [ms] (paper delays)")]:
        pts = rep["axes"][axis]
        if len(pts) < 2:
            continue
        for mode in ["onboard"] + EDGE_MODES:
            with open(os.path.join(out_dir, f"{axis}-{mode}.dat"), "w") as f:
                f.write("# x rms_mean rms_min rms_max max_mean max_min max_max\n")
                for x, key in pts:
                    c = rep["table"][key][mode]
                    r, m = c["rms_m"], c["max_m"]
                    if r["mean"] is None:
                        continue
                    f.write(f"{x} {r['mean']} {r['min']} {r['max']} {m['mean']} {m['min']} {m['max']}\n")
        xmax = pts[-1][0]
        marks = ""
        if axis == "delay":
            one_way = rep["paper_rtt_ms"] / 2
            marks = (f"set arrow from {one_way},graph 0 to {one_way},graph 1 nohead dt 3 lc rgb 'gray40'\n"
                     f"set label 'paper RTT {rep['paper_rtt_ms']} ms (about {one_way:.0f} ms each way)' at {one_way + 2},graph 0.05 tc rgb 'gray30'\n")
        curves = []
        for mode in ["onboard"] + EDGE_MODES:
            dat = f"{axis}-{mode}.dat"
            curves.append(f"'{dat}' u 1:2:3:4 w yerrorlines {styles[mode]} lw 2 pt 7 t '{mode} RMS'")
            curves.append(f"'{dat}' u 1:5 w lp {styles[mode]} lw 1 dt 2 pt 6 t '{mode} max'")
        script = f"""set terminal pngcairo size 1000,600 font ',11'
set output 'tolerance-{axis}.png'
set title 'Realistic profile ({rep['trajectory']}): tracking error vs {axis}, {len(rep['seeds'])} seed(s), {rep['flight_duration_s']:g} s flights'
set xlabel '{xlabel}'
set ylabel 'error after ramp-in [m] (log)'
set logscale y
set yrange [0.01:30]
set xrange [-{xmax * 0.02}:{xmax * 1.05}]
set grid
set key bottom right
set arrow from graph 0,first {rep['tolerance_m']} to graph 1,first {rep['tolerance_m']} nohead lw 2 lc rgb 'black'
set label "paper's tolerance {rep['tolerance_m']} m" at graph 0.7,first {rep['tolerance_m'] * 1.15}
{marks}plot {', '.join(curves)}
"""
        subprocess.run(["gnuplot"], input=script.encode(), cwd=out_dir, check=False)


def keep(out_dir, figures, results):
    os.makedirs(figures, exist_ok=True)
    for f in os.listdir(out_dir):
        if f.endswith(".png") or f in ("tolerance.md", "results.json"):
            shutil.copy(os.path.join(out_dir, f), figures)
    for r in results:
        src = os.path.join(out_dir, r["flight"])
        for f in ("summary.json", "link_emulator.json"):
            if os.path.exists(os.path.join(src, f)):
                os.makedirs(os.path.join(figures, "flights", r["flight"]), exist_ok=True)
                shutil.copy(os.path.join(src, f), os.path.join(figures, "flights", r["flight"], f))


if __name__ == "__main__":
    sys.exit(main())
