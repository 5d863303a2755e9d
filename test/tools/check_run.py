#!/usr/bin/env python3
"""Asserts on a run folder written by edgefly-recorder; prints every figure it checked, one line per
check (ok / FAIL / STALL), and exits 0 (all ok), 1 (a FAIL) or 3 (every failure a timing check whose
window overlaps a measured host stall: test/tools/stalls.py has the rule; the monitor's file is
$EDGEFLY_STALL_LOG or --stalls). Used by the closed-loop integration tests and the system tests; its
check functions are also called by resilience.py.

  check_run.py RUN_DIR [--rms-max M] [--max-error-max M] [--rtt-p99-max MS] [--chain-min F]
               [--final-state S] [--states-include A,B] [--states-exclude A,B] [--min-commands N]
               [--gap-max-ms MS] [--from-ns NS] [--landed] [--drift-max M] [--diagnostics-every N]
               [--fault-log FILE --relay-config FILE [--relay-set K=V ...]] [--hold-z Z --hold-tol M]
               [--stalls FILE] [--label TEXT] [--nominal-after-start] [--accepted-max N]
               [--odom-rejected-max N] [--rtt-median-ref RUN --rtt-median-delta-max MS]
               [--clock-offset OFFSET_S,DRIFT_PPM,ANCHOR_NS --offset-error-max-ms MS]

Every check first verifies its sample count against the minimum below (a run that recorded nothing
fails, it does not pass), and a statistic of an empty set (NaN / null in summary.json) is a FAIL that
names the empty set. Timing checks and their windows (where a stall must fall to explain a failure):
  RTT p99                 the flight (first to last loop-timing row); a STALL only if the p99 of the
                          cycles no stall explains meets the bound
  command gaps            each gap over the bound, widened by GAP_MARGIN_S; the stalls in it must
                          cover the gap's excess over the bound
  max error               the ERROR_LEAD_S before the largest error
  relay states            (final NOMINAL, states excluded) each excursion from NOMINAL: from
                          fresh_timeout before it left NOMINAL to the excursion's start, widened to hold
                          the longest command gap there (+-GAP_MARGIN_S); the stalls must cover that gap
                          minus fresh_timeout
  failsafe timing         COAST, FALLBACK, LAND each late: from the previous transition to it
Two hosts, two clocks (issue 16; test/system/clock_offset.sh): --clock-offset gives the robot clock
the shim applied (robot = real + offset + drift * (real - anchor)); every loop-timing sample's
estimated clock_offset_ms (edge minus robot) must be within --offset-error-max-ms of the applied one
at that sample, drift included, from sample --offset-settle-samples on (the relay's first filter
window; those before are printed), and be an estimate (offset_exact 0). --rtt-median-ref compares the
RTT median with an unshifted reference run flown back to back. --odom-rejected-max bounds the MPC's
stale + future odometry rejections (mpc_diagnostics.csv's cumulative counters, every controller).
Not timing (never re-judged): RMS error, counts, the chain fraction, states visited, the order of the
failsafe states, final altitude, drift, the diagnostics' decimation, the hover hold.
"""
import argparse
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stalls  # noqa: E402
from run_folder import RunFolder, num  # noqa: E402

# Sample counts a check needs before its bound means anything.
MIN_TRACK_SAMPLES = 500     # 5 s of the vehicle's 100 Hz odometry after the ramp-in (flights fly >= 14 s more)
MIN_RTT_SAMPLES = 1000      # a p99 over fewer rests on fewer than 10 cycles above it
MIN_STATUS_ROWS = 20        # 1 s of relay status at its default 20 Hz
MIN_DRIFT_SAMPLES = 100     # 1 s of odometry after the fault
MIN_DIAG_COMMANDS = 1000    # commands for the diagnostics' decimation to be judged (10 s at 100 Hz)
# Windows of the timing checks.
GAP_MARGIN_S = 0.05         # a stall just before or after a gap can delay its ends: 5 periods each side
ERROR_LEAD_S = 1.0          # the position loop's time scale: an error peaks within ~1 s of what caused it
FRESH_TIMEOUT_S = 0.05      # relay failsafe.fresh_timeout_s default (what a state excursion starts from)
# Failsafe timing: the relay acts on its 100 Hz tick and the recorder sees its status every status
# period; the last command before the fault may be up to one MPC period (10 ms) before its stamp.
FAILSAFE_EARLY_S = 0.02     # one MPC period + one relay tick
FAILSAFE_LATE_S = 0.03      # two relay ticks + 10 ms of scheduling, plus one status period (added below)
PRE_FAULT_S = 2.0           # the loop must have been NOMINAL this long before the fault (positive control)


# ---------------------------------------------------------------------------------------------------
# Checks shared with resilience.py
# ---------------------------------------------------------------------------------------------------
def finite(v, empty_set):
    """(value, text) of a statistic; NaN / None is the empty set named."""
    x = num(v)
    return (x, f"{x:.4g}") if math.isfinite(x) else (math.nan, f"no value (empty set: {empty_set})")


def check_gaps(v, run, bound_ms, t_from=-math.inf, t_to=math.inf, name="longest gap between accepted commands [ms]",
               min_commands=2):
    """One check for the largest gap, or one timing check per gap over the bound."""
    n = sum(1 for t, _ in run.timing if t_from <= t <= t_to)
    if not v.count(f"loop-timing rows (accepted commands) for '{name}'", n, max(2, min_commands)):
        return False
    gaps = run.gaps(t_from, t_to)
    over = [g for g in gaps if g[0] > bound_ms]
    if not over:
        g = max(gaps)
        return v.check(name, f"{g[0]:.1f} at t={g[1]:.2f} s", True, f"<= {bound_ms:g}")
    for g, ta, tb in over[:20]:
        v.check(name, f"{g:.1f} from t={ta:.2f} s", False, f"<= {bound_ms:g}", timing=True,
                window=(run.wall_ns(ta - GAP_MARGIN_S), run.wall_ns(tb + GAP_MARGIN_S)), need_ms=g - bound_ms)
    if len(over) > 20:
        v.check(f"{name}: gaps over the bound", len(over), False, "<= 20 listed (too many to be stalls)")
    return False


def excursion_window(run, t_start, fresh_s=FRESH_TIMEOUT_S):
    """Window and need of a relay excursion from NOMINAL starting at t_start (recorder time): from
    fresh_s before the relay left NOMINAL (the command gap that caused it) to t_start."""
    # The NOMINAL exit that led here: the first non-NOMINAL row after the last NOMINAL one before t_start.
    t_exit = t_start
    for t, r in reversed(run.status):
        if t > t_start:
            continue
        if r["state"] == "NOMINAL":
            break
        t_exit = t
    t0 = t_exit - fresh_s - GAP_MARGIN_S
    t1 = t_start + GAP_MARGIN_S
    gaps = run.gaps(t0, t_start)
    longest = max((g for g, _, _ in gaps), default=(t_start - t0) * 1e3)
    # The window holds the whole of the longest gap there (it may begin before t0 or end after
    # t_start), widened by the gap margin: the stalls that must explain it may lie anywhere in it.
    for g, ta, tb in gaps:
        if g == longest:
            t0, t1 = min(t0, ta - GAP_MARGIN_S), max(t1, tb + GAP_MARGIN_S)
    # Commands may stop altogether (no row after t0): the gap reaches at least to t_start.
    last = run.command_before(t_start)
    if last is not None and run.command_after(last) is None:
        longest = max(longest, (t_start - last) * 1e3)
        t0 = min(t0, last - GAP_MARGIN_S)
    return (run.wall_ns(t0), run.wall_ns(t1)), max(0.0, longest - fresh_s * 1e3)


def check_states(v, run, allowed, t_from=-math.inf, t_to=math.inf, name="relay states", fresh_s=FRESH_TIMEOUT_S):
    """Relay states in the window only from `allowed`; each excursion outside it is a timing check."""
    times = [t for t, _ in run.status if t_from <= t <= t_to]
    # At least half the rows of the relay's 20 Hz status over the window, at most MIN_STATUS_ROWS.
    span = min(t_to, run.status[-1][0]) - max(t_from, run.status[0][0]) if run.status else 0.0
    if not v.count(f"relay status rows for '{name}'", len(times), min(MIN_STATUS_ROWS, max(1, int(span * 10)))):
        return False
    eps = run.episodes(t_from, t_to)
    bad = [e for e in eps if e[0] not in allowed]
    seq = " > ".join(e[0] for e in eps) if len(eps) <= 9 else f"{len(eps)} episodes"
    if not bad:
        return v.check(name, seq, True, "only " + "/".join(sorted(allowed)))
    for st, ta, tb in bad[:10]:
        timing = st in ("COAST", "FALLBACK", "LAND")
        window, need = excursion_window(run, ta, fresh_s) if timing else (None, 0.0)
        v.check(f"{name}: {st}", f"{st} at t={ta:.2f}..{tb:.2f} s ({seq})", False,
                "only " + "/".join(sorted(allowed)), timing=timing, window=window, need_ms=need)
    return False


def check_max_error(v, run, bound_m, t_from, t_to=math.inf, name="max error [m]", min_samples=MIN_TRACK_SAMPLES):
    errs = [(e, t) for t, e in run.track if t_from <= t <= t_to]
    if not v.count(f"tracking samples for '{name}'", len(errs), min_samples):
        return False
    e, t = max(errs)
    ok = e <= bound_m
    return v.check(name, f"{e:.4f} at t={t:.2f} s", ok, f"<= {bound_m:g}", timing=True,
                   window=(run.wall_ns(t - ERROR_LEAD_S), run.wall_ns(t)))


def check_rtt_p99(v, run, bound_ms):
    s = run.summary
    n = int(num(s["timing"]["rtt_ms"].get("count", 0)) or 0)
    if not v.count("RTT (loop-timing rows with an RTT)", n, MIN_RTT_SAMPLES):
        return False
    p99, text = finite(s["timing"]["rtt_ms"].get("p99"), "RTT")
    rows = [(t, num(r["rtt_ms"])) for t, r in run.timing if math.isfinite(num(r["rtt_ms"]))]

    def without_stalls(monitor):
        kept = [rtt for t, rtt in rows
                if not (rtt > bound_ms and stalls.cycle_explained(monitor, run.wall_ns(t), rtt, bound_ms))]
        p = percentile(kept, 0.99)
        return p <= bound_ms, f"p99 of the {len(kept)} cycles no stall explains: {p:.3f} ms"

    t0, t1 = run.span()
    return v.check("RTT p99 [ms]", text, math.isfinite(p99) and p99 <= bound_ms, f"<= {bound_ms:g}", timing=True,
                   window=(t0, t1), explain=without_stalls)


def percentile(xs, q):
    """Linear interpolation between order statistics (the recorder's definition); NaN for none."""
    if not xs:
        return math.nan
    xs = sorted(xs)
    pos = q * (len(xs) - 1)
    lo = int(math.floor(pos))
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (pos - lo)


# ---------------------------------------------------------------------------------------------------
# The failsafe: order and timing of NOMINAL -> COAST -> FALLBACK -> LAND from the fault's own stamp
# ---------------------------------------------------------------------------------------------------
def fault_stamp(path):
    """The fault's wall-clock stamp [ns]: the 'fault_wall_ns=N' its process logged."""
    if not os.path.exists(path):
        return None
    with open(path, errors="replace") as f:
        for line in f:
            m = re.search(r"fault_wall_ns=(\d+)", line)
            if m:
                return int(m.group(1))
    return None


def relay_config(config, sets):
    """The relay's effective configuration, from the relay itself (--print-config)."""
    import yaml
    exe = os.path.join(os.environ.get("EDGEFLY_BIN", ""), "edgefly-command-relay") if os.environ.get("EDGEFLY_BIN") \
        else "edgefly-command-relay"
    cmd = [exe, "--config", config, "--print-config"] + [a for kv in sets for a in ("--set", kv)]
    return yaml.safe_load(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def check_failsafe(v, run, fault_ns, cfg):
    fs = cfg["failsafe"]
    fresh, coast_max, fb_timeout = float(fs["fresh_timeout_s"]), float(fs["coast_max_s"]), float(fs["fallback_timeout_s"])
    status_period = 1.0 / min(float(cfg.get("status_rate_hz", 20.0)), float(cfg.get("rate_hz", 100.0)))
    late = FAILSAFE_LATE_S + status_period
    t_f = run.rel_s(fault_ns)
    print(f"  fault at t={t_f:.3f} s (its own stamp); relay failsafe.fresh_timeout_s {fresh:g}, coast_max_s "
          f"{coast_max:g}, fallback_timeout_s {fb_timeout:g}; tolerance -{FAILSAFE_EARLY_S * 1e3:.0f}/+{late * 1e3:.0f} ms "
          f"(status every {status_period * 1e3:.0f} ms)")
    # Positive control: the loop flew NOMINAL on fresh commands right up to the fault.
    check_states(v, run, {"NOMINAL"}, t_f - PRE_FAULT_S, t_f, name=f"relay states in the {PRE_FAULT_S:g} s before the fault",
                 fresh_s=fresh)
    n_cmd = sum(1 for t, _ in run.timing if t_f - PRE_FAULT_S <= t <= t_f)
    v.count(f"commands accepted in the {PRE_FAULT_S:g} s before the fault", n_cmd, int(PRE_FAULT_S * 100 * 0.8))
    eps = [e for e in run.episodes(t_f, math.inf)]
    # The episode the fault began in is NOMINAL (up to the first transition after the stamp).
    after = [e for e in eps if not (e[0] == "NOMINAL" and e is eps[0])]
    seq = [e[0] for e in after]
    want = ["COAST", "FALLBACK", "LAND"]
    ok_order = seq[:3] == want and all(s == "DISARMED" for s in seq[3:])
    v.check("relay states after the fault, in order", " > ".join(seq) or "none", ok_order,
            "COAST > FALLBACK > LAND [> DISARMED]")
    if not ok_order:
        return False
    t_coast, t_fb, t_land = after[0][1], after[1][1], after[2][1]
    ok = True
    for what, t_prev, t_at, expect, prev_name in (("COAST", t_f, t_coast, fresh, "the fault"),
                                                 ("FALLBACK", t_coast, t_fb, coast_max, "COAST"),
                                                 ("LAND", t_fb, t_land, fb_timeout, "FALLBACK")):
        d = t_at - t_prev
        early, is_late = d < expect - FAILSAFE_EARLY_S, d > expect + late
        ok &= v.check(f"{what} after {prev_name} [s]", f"{d:.3f}", not early and not is_late,
                      f"{expect:g} -{FAILSAFE_EARLY_S:g}/+{late:.3f}", timing=is_late,
                      window=(run.wall_ns(t_prev), run.wall_ns(t_at)), need_ms=(d - expect - late) * 1e3)
    return ok


# ---------------------------------------------------------------------------------------------------
# The command line
# ---------------------------------------------------------------------------------------------------
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--rms-max", type=float)
    ap.add_argument("--max-error-max", type=float, help="largest tracking error after the ramp-in (or --from-ns)")
    ap.add_argument("--rtt-p99-max", type=float)
    ap.add_argument("--chain-min", type=float)
    ap.add_argument("--final-state")
    ap.add_argument("--states-include")
    ap.add_argument("--states-exclude")
    ap.add_argument("--min-commands", type=int, default=1)
    ap.add_argument("--gap-max-ms", type=float, help="longest gap between accepted commands (relay.max_command_gap_ms)")
    ap.add_argument("--from-ns", type=int, help="judge gaps, max error and states only from this wall-clock time on")
    ap.add_argument("--landed", action="store_true", help="vehicle ends below 0.3 m")
    ap.add_argument("--drift-max", type=float, help="horizontal drift from the fault (or the first COAST) to the end [m]")
    ap.add_argument("--diagnostics-every", type=int, help="MPC diagnostics decimation (mpc diagnostics_every)")
    ap.add_argument("--fault-log", help="log of the fault's process, with its 'fault_wall_ns=N' stamp")
    ap.add_argument("--fault-ns", type=int, help="the fault's wall-clock stamp [ns] (instead of --fault-log)")
    ap.add_argument("--failsafe", action="store_true",
                    help="from the fault: NOMINAL -> COAST -> FALLBACK -> LAND in order, each on the relay's time")
    ap.add_argument("--recovery-max-s", type=float, help="from the fault to NOMINAL again (after leaving it) [s]")
    ap.add_argument("--relay-config", help="the relay's config file (its failsafe.* times, read by the relay)")
    ap.add_argument("--relay-set", action="append", default=[], help="a relay --set override of the flight")
    ap.add_argument("--hold-z", type=float, help="hover altitude [m] held from --hold-from-s to the fault")
    ap.add_argument("--hold-tol", type=float, default=0.05)
    ap.add_argument("--hold-from-s", type=float, default=8.0)
    ap.add_argument("--stalls", default=os.environ.get("EDGEFLY_STALL_LOG"), help="the stall monitor's file")
    ap.add_argument("--label", default="", help="names this run in STALL lines (e.g. the vehicle)")
    ap.add_argument("--nominal-after-start", action="store_true",
                    help="relay NOMINAL on every status row from its first NOMINAL to the end")
    ap.add_argument("--accepted-max", type=int, help="at most this many commands accepted (a negative control)")
    ap.add_argument("--odom-rejected-max", type=int, help="MPC odometry rejected as stale or future, at most")
    ap.add_argument("--rtt-median-ref", help="an unshifted reference run folder, flown back to back")
    ap.add_argument("--rtt-median-delta-max", type=float, default=0.5, help="|RTT median - the reference's| [ms]")
    ap.add_argument("--clock-offset", help="the robot clock applied: OFFSET_S,DRIFT_PPM,ANCHOR_NS (--clock-offset=-3600,... for a negative offset)")
    ap.add_argument("--offset-error-max-ms", type=float, default=1.0,
                    help="|estimated - applied clock offset| at every loop-timing sample [ms]")
    ap.add_argument("--offset-settle-samples", type=int, default=0,
                    help="judge the offset from this loop-timing sample on (the relay's filter window: "
                         "timing.offset_window); the earlier ones are printed, not judged")
    a = ap.parse_args(argv)

    path = os.path.join(a.run, "summary.json")
    if not os.path.exists(path):
        print(f"FAIL: {path} missing (the recorder did not finish; see {a.run}/logs)")
        return 1
    v = stalls.Verdict(stalls.load_monitor(a.stalls), a.label or os.path.basename(os.path.normpath(a.run)))
    if v.monitor is not None:
        m = v.monitor
        print(f"  stall monitor: {a.stalls} ({m.header.get('policy')}{'' if m.prioritized else ', unprioritized'}, "
              f"{len(m.stalls)} stalls so far)")
    run = RunFolder(a.run)
    s = run.summary
    if run.t0_ns is None:
        if s.get("source") == "edgefly-fleet-sim":
            return summary_only(v, a, s)
        v.count("odometry rows (the recorder's clock origin)", 0, 1)
        return v.finish()
    t_from = run.rel_s(a.from_ns) if a.from_ns else -math.inf
    rel = s["relay"]

    v.check("commands accepted", rel["accepted"], num(rel["accepted"]) >= a.min_commands, f">= {a.min_commands}")
    settled = max(run.t_settled(), t_from)
    if a.rms_max is not None:
        n = len(run.track_after(run.t_settled()))
        if v.count("tracking after the ramp-in", n, MIN_TRACK_SAMPLES):
            x, text = finite(s["tracking"]["rms_error_after_ramp_m"], "tracking after the ramp-in")
            v.check("RMS error after ramp [m]", text, x <= a.rms_max, f"<= {a.rms_max}")
    if a.max_error_max is not None:
        check_max_error(v, run, a.max_error_max, settled, name="max error after ramp [m]" if not a.from_ns
                        else "max error from --from-ns [m]", min_samples=MIN_TRACK_SAMPLES if not a.from_ns else 100)
    if a.rtt_p99_max is not None:
        check_rtt_p99(v, run, a.rtt_p99_max)
    if a.chain_min is not None:
        seen = int(num(s["timing"].get("commands_seen", 0)) or 0)
        if v.count("commands seen (the chain fraction's denominator)", seen, max(1, a.min_commands)):
            x, text = finite(s["timing"]["complete_chain_fraction"], "commands seen")
            v.check("complete timing chain", text, x >= a.chain_min, f">= {a.chain_min}")
    if a.gap_max_ms is not None:
        check_gaps(v, run, a.gap_max_ms, t_from, min_commands=a.min_commands)
    if a.final_state:
        if v.count("relay status rows", len(run.status), MIN_STATUS_ROWS):
            final = rel["final_state"]
            timing = a.final_state == "NOMINAL" and final in ("COAST", "FALLBACK", "LAND")
            window, need = excursion_window(run, run.episodes()[-1][1]) if timing else (None, 0.0)
            v.check("relay final state", final, final == a.final_state, f"== {a.final_state}", timing=timing,
                    window=window, need_ms=need)
    seq = [e[0] for e in run.episodes(t_from)]
    if a.states_include:
        if v.count("relay status rows", len(run.status), MIN_STATUS_ROWS):
            for st in a.states_include.split(","):  # each of A,B; A|B: either
                v.check(f"relay visited {st}" + (" (from --from-ns)" if a.from_ns else ""), " -> ".join(seq),
                        any(x in seq for x in st.split("|")), "must include")
    if a.states_exclude:
        excluded = set(a.states_exclude.split(","))
        seen = {e[0] for e in run.episodes(t_from)}
        check_states(v, run, seen - excluded, t_from, name=f"relay never {'/'.join(sorted(excluded))}")
    fault_ns = a.fault_ns
    if a.fault_log:
        fault_ns = fault_stamp(a.fault_log)
        if not v.check("the fault's own stamp", a.fault_log, fault_ns is not None, "fault_wall_ns=N logged"):
            return v.finish()
    if fault_ns:
        print_changes(run, fault_ns)
    if a.failsafe:
        if not v.check("a fault stamp for the failsafe checks", fault_ns, fault_ns is not None, "--fault-log or --fault-ns"):
            return v.finish()
        check_failsafe(v, run, fault_ns, relay_config(a.relay_config or "bringup/uav1/command_relay.yaml", a.relay_set))
    if a.recovery_max_s is not None:
        check_recovery(v, run, fault_ns, a.recovery_max_s)
    if a.hold_z is not None:
        t_end = run.rel_s(fault_ns) if fault_ns else math.inf
        t_start = float(run.odom[0]["t_s"]) + a.hold_from_s
        hold = [abs(float(r["z_m"]) - a.hold_z) for r in run.odom if t_start <= float(r["t_s"]) < t_end]
        if v.count("odometry during the hover hold", len(hold), 300):
            v.check(f"hover altitude error before the fault [m] (z = {a.hold_z:g})", f"{max(hold):.4f}",
                    max(hold) <= a.hold_tol, f"<= {a.hold_tol:g}")
    if a.landed:
        if v.count("odometry rows", len(run.odom), 1):
            z = float(run.odom[-1]["z_m"])
            v.check("final altitude [m]", round(z, 3), z < 0.3, "< 0.3 (landed)")
    if a.drift_max is not None:
        if fault_ns:
            t_fault, what = run.rel_s(fault_ns), "the fault's stamp"
        else:
            t_fault, what = next((t for t, r in run.status if r["state"] == "COAST"), None), "the first COAST"
        after = [r for r in run.odom if t_fault is not None and float(r["t_s"]) >= t_fault]
        if t_fault is None:
            v.check("horizontal drift after the fault", "no COAST seen", False, f"<= {a.drift_max}")
        elif v.count(f"odometry after {what}", len(after), MIN_DRIFT_SAMPLES):
            p0 = min(run.odom, key=lambda r: abs(float(r["t_s"]) - t_fault))
            d = max(math.hypot(float(r["x_m"]) - float(p0["x_m"]), float(r["y_m"]) - float(p0["y_m"])) for r in after)
            v.check(f"max horizontal drift after {what} [m]", round(d, 3), d <= a.drift_max, f"<= {a.drift_max}")
    if a.diagnostics_every:
        check_diagnostics(v, run, a.diagnostics_every)
    if a.nominal_after_start:
        t_nom = next((t for t, r in run.status if r["state"] == "NOMINAL"), None)
        if v.check("relay reached NOMINAL", "never" if t_nom is None else f"at t={t_nom:.2f} s", t_nom is not None,
                   "it must"):
            check_states(v, run, {"NOMINAL"}, t_from=t_nom, name="relay NOMINAL throughout after its first NOMINAL")
    if a.accepted_max is not None:
        if v.count("relay status rows", len(run.status), MIN_STATUS_ROWS):
            v.check("commands accepted (negative control)", rel["accepted"], num(rel["accepted"]) <= a.accepted_max,
                    f"<= {a.accepted_max}")
    if a.odom_rejected_max is not None:
        check_odom_rejected(v, run, a.odom_rejected_max)
    if a.rtt_median_ref:
        check_rtt_median_ref(v, run, a.rtt_median_ref, a.rtt_median_delta_max)
    if a.clock_offset:
        check_clock_offset(v, run, a.clock_offset, a.offset_error_max_ms, a.offset_settle_samples)
    return v.finish()


def rtt_median(run):
    xs = sorted(x for x in (num(r["rtt_ms"]) for _, r in run.timing) if x == x)
    return xs, (percentile(xs, 0.5) if xs else math.nan)


def check_odom_rejected(v, run, bound):
    """The MPC's stale + future odometry rejections: the largest of each controller's cumulative counters."""
    from run_folder import read_csv
    diags = read_csv(os.path.join(run.dir, "mpc_diagnostics.csv"))
    if not v.count("MPC diagnostics rows", len(diags), 1):
        return False
    if "odom_rejected_future" not in diags[0]:
        return v.check("mpc_diagnostics.csv has odom_rejected_future", sorted(diags[0]), False, "a recorder that writes it")
    worst = {}
    for r in diags:
        n = int(r["odom_rejected_stale"]) + int(r["odom_rejected_future"])
        worst[r["controller"]] = max(worst.get(r["controller"], 0), n)
    total = sum(worst.values())
    return v.check("MPC odometry rejected as stale or future", total, total <= bound, f"<= {bound}")


def check_rtt_median_ref(v, run, ref_dir, bound_ms):
    """The RTT median against a reference run's (the same flight without the clock shift)."""
    ref = RunFolder(ref_dir)
    xs, med = rtt_median(run)
    rs, ref_med = rtt_median(ref)
    if not (v.count("RTT samples", len(xs), MIN_RTT_SAMPLES) and v.count("reference RTT samples", len(rs), MIN_RTT_SAMPLES)):
        return False
    d = abs(med - ref_med)
    return v.check(f"RTT median vs the reference {os.path.basename(os.path.normpath(ref_dir))} [ms]",
                   f"{med:.3f} vs {ref_med:.3f} (delta {d:.3f})", d <= bound_ms, f"delta <= {bound_ms:g}")


def applied_offset_ms(robot_ns, offset_s, drift_ppm, anchor_ns):
    """Edge minus robot clock [ms] when the robot clock reads robot_ns: the shim's
    robot = real + offset + drift * (real - anchor), inverted exactly (the edge clock is real)."""
    d = drift_ppm * 1e-6
    real_minus_anchor = (robot_ns - anchor_ns - offset_s * 1e9) / (1.0 + d)
    return (real_minus_anchor - (robot_ns - anchor_ns)) * 1e-6


def check_clock_offset(v, run, spec, bound_ms, settle=0):
    """The relay's estimated clock offset at each loop-timing sample against the one applied then,
    from sample `settle` on: the relay's minimum-delay filter holds the least-delayed exchange of its
    last timing.offset_window; before its first window is full, a start-up exchange (the first
    commands after discovery) can be asymmetric by a millisecond or two. Those are printed."""
    try:
        offset_s, drift_ppm, anchor_ns = (float(x) for x in spec.split(","))
    except ValueError:
        return v.check("--clock-offset", spec, False, "OFFSET_S,DRIFT_PPM,ANCHOR_NS")
    if not v.count("loop-timing samples (offset estimates)", len(run.timing), MIN_RTT_SAMPLES):
        return False
    errs, exact = [], 0
    for t, r in run.timing:
        robot_ns = run.wall_ns(t)
        errs.append(abs(num(r["clock_offset_ms"]) - applied_offset_ms(robot_ns, offset_s, drift_ppm, int(anchor_ns))))
        exact += r.get("offset_exact") == "1"
    v.check("loop-timing samples split as one host (offset_exact)", exact, exact == 0, "0: the robot is another host")
    if settle > 0:
        early = errs[:settle]
        print(f"  offset error of the first {len(early)} samples (the filter's first window, not judged): "
              f"max {max(early):.3f} ms")
        errs = errs[settle:]
    if not v.count(f"loop-timing samples after the first {settle}", len(errs), MIN_RTT_SAMPLES // 2):
        return False
    worst = max(errs)
    first, last = (applied_offset_ms(run.wall_ns(run.timing[i][0]), offset_s, drift_ppm, int(anchor_ns)) for i in (0, -1))
    print(f"  applied offset (edge - robot) {first:.3f} ms at the first sample, {last:.3f} ms at the last")
    errs.sort()
    return v.check(f"|estimated - applied clock offset| max from sample {settle} [ms]",
                   f"{worst:.3f} (median {errs[len(errs) // 2]:.3f})",
                   worst <= bound_ms, f"<= {bound_ms:g}")


def summary_only(v, a, s):
    """A run folder with summary.json (and tracking.csv) only: edgefly-fleet-sim writes no per-command
    CSVs, so a timing check has no window here and its failure is not re-judged (a FAIL). Counts
    still come before bounds, from the summary's own counts."""
    print("  (summary.json only, written by edgefly-fleet-sim: timing checks cannot be windowed, a failure is a FAIL)")
    rel, tim, trk = s["relay"], s["timing"], s["tracking"]
    v.check("commands accepted", rel["accepted"], num(rel["accepted"]) >= a.min_commands, f">= {a.min_commands}")
    if a.rms_max is not None and v.count("tracking after the ramp-in", int(num(trk.get("samples_after_ramp")) or 0),
                                         MIN_TRACK_SAMPLES):
        x, text = finite(trk["rms_error_after_ramp_m"], "tracking after the ramp-in")
        v.check("RMS error after ramp [m]", text, x <= a.rms_max, f"<= {a.rms_max}")
    if a.max_error_max is not None and v.count("tracking after the ramp-in", int(num(trk.get("samples_after_ramp")) or 0),
                                               MIN_TRACK_SAMPLES):
        x, text = finite(trk["max_error_after_ramp_m"], "tracking after the ramp-in")
        v.check("max error after ramp [m]", text, x <= a.max_error_max, f"<= {a.max_error_max}", timing=True)
    if a.rtt_p99_max is not None and v.count("RTT", int(num(tim["rtt_ms"].get("count")) or 0), MIN_RTT_SAMPLES):
        x, text = finite(tim["rtt_ms"]["p99"], "RTT")
        v.check("RTT p99 [ms]", text, x <= a.rtt_p99_max, f"<= {a.rtt_p99_max:g}", timing=True)
    seen = int(num(tim.get("commands_seen")) or 0)
    if a.chain_min is not None and v.count("commands seen (the chain fraction's denominator)", seen, max(1, a.min_commands)):
        x, text = finite(tim["complete_chain_fraction"], "commands seen")
        v.check("complete timing chain", text, x >= a.chain_min, f">= {a.chain_min}")
    if a.gap_max_ms is not None and v.count("commands seen (for the longest gap)", seen, max(2, a.min_commands)):
        x, text = finite(rel["max_command_gap_ms"], "commands seen")
        v.check("longest gap between accepted commands [ms]", text, x <= a.gap_max_ms, f"<= {a.gap_max_ms:g}", timing=True)
    seq = rel.get("state_sequence", [])
    if a.final_state and v.count("relay states recorded", len(seq), 1):
        v.check("relay final state", rel["final_state"], rel["final_state"] == a.final_state, f"== {a.final_state}",
                timing=a.final_state == "NOMINAL")
    for st in (a.states_include.split(",") if a.states_include else []):
        v.check(f"relay visited {st}", " -> ".join(seq), any(x in seq for x in st.split("|")), "must include")
    for st in (a.states_exclude.split(",") if a.states_exclude else []):
        v.check(f"relay never {st}", " -> ".join(seq), st not in seq, "must exclude", timing=True)
    unsupported = [f for f in ("from_ns", "fault_log", "fault_ns", "failsafe", "recovery_max_s", "landed", "drift_max",
                               "hold_z", "diagnostics_every") if getattr(a, f) not in (None, False)]
    if unsupported:
        v.check("flags that need the recorder's CSVs", unsupported, False, "none with a summary-only run folder")
    return v.finish()


def print_changes(run, fault_ns):
    """Every relay state change on the fault's clock (not a check: says where a refused state was)."""
    t_f = run.rel_s(fault_ns)
    eps = run.episodes()
    print("  relay state changes (time from the fault): " + ", ".join(f"{st} at {t - t_f:+.2f} s" for st, t, _ in eps))


def check_recovery(v, run, fault_ns, bound_s):
    """From the fault to NOMINAL again after the relay left it (a timing check: the window is that time)."""
    if not v.check("a fault stamp for the recovery check", fault_ns, fault_ns is not None, "--fault-log or --fault-ns"):
        return False
    t_f = run.rel_s(fault_ns)
    left = next((t for t, r in run.status if t >= t_f and r["state"] != "NOMINAL"), None)
    back = next((t for t, r in run.status if left is not None and t > left and r["state"] == "NOMINAL"), None)
    if not v.check("relay left NOMINAL after the fault", "never" if left is None else f"after {(left - t_f) * 1e3:.0f} ms",
                   left is not None, "it must (the fault reached the vehicle's relay)"):
        return False
    end = back if back is not None else (run.status[-1][0] if run.status else t_f)
    rec = (back - t_f) if back is not None else math.inf
    return v.check("fault -> NOMINAL again [s]", "never" if back is None else f"{rec:.2f}", rec <= bound_s,
                   f"<= {bound_s:g}", timing=True, window=(run.wall_ns(t_f), run.wall_ns(end)),
                   need_ms=(rec - bound_s) * 1e3)


def check_diagnostics(v, run, every):
    """MPC diagnostics are decimated (every Nth solve) unless a solve is not OK or an input was rejected;
    their cumulative solve counter still accounts for every command that flew."""
    from run_folder import read_csv
    cmds = read_csv(os.path.join(run.dir, "command.csv"))
    diags = read_csv(os.path.join(run.dir, "mpc_diagnostics.csv"))
    if not v.count("commands recorded (command.csv)", len(cmds), MIN_DIAG_COMMANDS):
        return False
    solves = int(num(run.summary["mpc"]["solves"]) or 0)
    events = sum(1 for r in diags if r["status"] != "0")
    lo, hi = len(cmds) / (every * 1.2), len(cmds) / (every * 0.8) + events + 5
    v.check(f"diagnostics samples ({events} not OK) for {len(cmds)} commands", len(diags), lo <= len(diags) <= hi,
            f"{lo:.0f} .. {hi:.0f} (every {every}th solve, plus each not OK)")
    return v.check("solves from the diagnostics' counters", solves, abs(solves - len(cmds)) <= 0.02 * len(cmds) + 10,
                   f"{len(cmds)} commands +- 2 % + 10")


if __name__ == "__main__":
    sys.exit(main())
