#!/usr/bin/env python3
"""Verdict of `secure_loop.sh overhead` (docs/security.md): the loop's RTT with DDS Security against
without, over back-to-back pairs of circle flights.

    overhead_verdict.py [--ratio-max R] [--min-rtt-per-s N] [--out FILE] RUN:T0:T1 ...

Each argument is one flight, plain and secure alternating (plain first): the run under runs/ and the
wall-clock seconds (UNIX, as `date +%s.%N`) when its launch started and ended. Checks, in order:
  1. every flight's recorder heard the relay (relay.final_state not NONE) and recorded at least
     --min-rtt-per-s RTT samples per second of flight (the loop runs at 100 Hz): an empty or short
     set has no median to compare. A flight that fails here is a FAIL of its own, never flown again;
  2. the median over the pairs of (secure RTT median / plain RTT median) <= --ratio-max.
Check 2 is a timing check: `judge()` returns the window it judged (`window`: first start to last end,
and each pair's), for a stall monitor to tell a host stall from a fault. Check 1 is not timing.
Exit 0 pass, 1 FAIL.
"""
import argparse
import json
import statistics
import sys


def flight_row(run, t0, t1):
    """The numbers of one flight from runs/RUN/summary.json."""
    s = json.load(open(f"runs/{run}/summary.json"))
    r = s["timing"]["rtt_ms"]
    cpu = {k: None if v["total_pct"] is None else round(v["total_pct"], 1)  # null: no CPU sample
           for k, v in s["cpu"].items() if isinstance(v, dict)}
    return {"run": run, "start_s": t0, "end_s": t1, "duration_s": s["duration_s"],
            "relay_final_state": s["relay"]["final_state"], "rtt_count": r["count"],
            "rtt_median_ms": r["median"], "rtt_p99_ms": r["p99"],
            "rms_error_m": s["tracking"]["rms_error_after_ramp_m"], "cpu_pct": cpu}


def judge(flights, ratio_max, min_rtt_per_s):
    """flights: [(run, t0_s, t1_s)], plain and secure alternating. Returns a dict with `ok`, `timing`
    (True when the only failure is the ratio, a timing check), `problems`, `ratio`, `pairs` and
    `window` {start_s, end_s, pairs: [[start_s, end_s]]} (wall-clock UNIX seconds)."""
    if not flights or len(flights) % 2:
        raise ValueError(f"{len(flights)} flights: need plain/secure pairs")
    rows = [flight_row(*f) for f in flights]
    problems = []
    for x in rows:
        need = min_rtt_per_s * x["duration_s"]
        if x["relay_final_state"] == "NONE":
            problems.append(f"{x['run']}: the recorder heard nothing from the relay in {x['duration_s']:.0f} s "
                            f"(relay.final_state NONE): the recorder's and the relay's participants never exchanged "
                            f"data; see runs/{x['run']}/logs/recorder.log and relay.log")
        elif x["rtt_count"] < need:
            problems.append(f"{x['run']}: {x['rtt_count']} RTT samples, fewer than {need:.0f} "
                            f"({min_rtt_per_s:g}/s over {x['duration_s']:.0f} s)")
    pairs = [(rows[i], rows[i + 1]) for i in range(0, len(rows), 2)]
    window = {"start_s": rows[0]["start_s"], "end_s": rows[-1]["end_s"],
              "pairs": [[p["start_s"], s["end_s"]] for p, s in pairs]}
    verdict = {"ok": False, "timing": False, "problems": problems, "ratio": None, "ratio_max": ratio_max,
               "min_rtt_per_s": min_rtt_per_s, "window": window,
               "pairs": [{"plain": p, "secure": s} for p, s in pairs]}
    if problems:
        return verdict
    ratios = [s["rtt_median_ms"] / p["rtt_median_ms"] for p, s in pairs]
    for pair, r in zip(verdict["pairs"], ratios):
        pair["rtt_median_ratio"] = r
    verdict["ratio"] = statistics.median(ratios)
    verdict["ok"] = verdict["ratio"] <= ratio_max
    if not verdict["ok"]:
        verdict["timing"] = True
        verdict["problems"].append(f"RTT median ratio secure/plain {verdict['ratio']:.2f} > {ratio_max:g} "
                                   f"(per pair {', '.join(f'{r:.2f}' for r in ratios)})")
    return verdict


def fmt(v, spec):
    return "-" if v is None else format(v, spec)  # an empty statistic may be null (NaN) in summary.json


def print_table(verdict):
    print("| pair | security | RTT median [ms] | RTT p99 [ms] | RTT samples | RMS err [m] | CPU % mpc / relay / vehicle | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for n, pair in enumerate(verdict["pairs"], 1):
        for label in ("plain", "secure"):
            x, c = pair[label], pair[label]["cpu_pct"]
            r = pair.get("rtt_median_ratio")
            print(f"| {n} | {'off' if label == 'plain' else 'on'} | {fmt(x['rtt_median_ms'], '.2f')} | "
                  f"{fmt(x['rtt_p99_ms'], '.2f')} | {x['rtt_count']} | {fmt(x['rms_error_m'], '.4f')} | {c.get('edgefly-mpc')} / "
                  f"{c.get('edgefly-command-relay')} / {c.get('edgefly-state-publisher')} | "
                  f"{f'{r:.2f}' if label == 'secure' and r is not None else ''} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("flights", nargs="+", help="RUN:T0:T1, plain and secure alternating")
    ap.add_argument("--ratio-max", type=float, default=2.0)
    ap.add_argument("--min-rtt-per-s", type=float, default=20.0,
                    help="RTT samples per second of flight each flight needs (a fifth of the loop's 100 Hz: a loaded host thins the chain, an empty one has no median)")
    ap.add_argument("--out", help="write the verdict as JSON")
    a = ap.parse_args()
    flights = []
    for f in a.flights:
        run, t0, t1 = f.rsplit(":", 2)
        flights.append((run, float(t0), float(t1)))
    v = judge(flights, a.ratio_max, a.min_rtt_per_s)
    print_table(v)
    if a.out:
        json.dump(v, open(a.out, "w"), indent=1)
    w = v["window"]
    if v["ok"]:
        print(f"RTT median ratio secure/plain, median of {len(v['pairs'])} pairs: {v['ratio']:.2f} "
              f"(bound <= {a.ratio_max:g}); window {w['start_s']:.3f}-{w['end_s']:.3f}; written to {a.out}")
        return 0
    for p in v["problems"]:
        print(f"FAIL: {p}", file=sys.stderr)
    print(f"FAIL ({'timing' if v['timing'] else 'not timing'}): window {w['start_s']:.3f}-{w['end_s']:.3f} "
          f"(UNIX s), pairs {', '.join(f'{a:.3f}-{b:.3f}' for a, b in w['pairs'])}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
