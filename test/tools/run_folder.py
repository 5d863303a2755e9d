"""Reading a run folder written by edgefly-recorder, once, for every verdict (check_run.py,
resilience.py, the loop benchmark): the summary, the CSVs, the recorder's time origin on the wall
clock, command gaps and windows of the flight.

The recorder's CSVs carry t_s = stamp - t0 (seconds since its own t0 on CLOCK_REALTIME); odometry.csv
also carries stamp_ns, so t0 = stamp_ns - t_s (the median over the first rows, immune to a rogue's
rows). loop_timing.csv has one row per command the relay accepted, at the relay's receive time
(its header stamp): RTT = that time - the odometry stamp the command was solved from.
"""
import csv
import json
import math
import os


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def num(v):
    """A summary.json number: NaN for null (nlohmann writes NaN as null), a missing key, or text."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


class RunFolder:
    def __init__(self, path, max_plausible_error_m=None):
        self.dir = path
        p = os.path.join(path, "summary.json")
        self.summary = None
        if os.path.exists(p):
            with open(p) as f:
                self.summary = json.load(f)
        self.odom = read_csv(os.path.join(path, "odometry.csv"))
        offs = sorted(int(r["stamp_ns"]) - float(r["t_s"]) * 1e9 for r in self.odom[:2000])
        self.t0_ns = int(offs[len(offs) // 2]) if offs else None
        self.timing = sorted(((float(r["t_s"]), r) for r in read_csv(os.path.join(path, "loop_timing.csv"))),
                             key=lambda x: x[0])
        self.status = [(float(r["t_s"]), r) for r in read_csv(os.path.join(path, "relay_status.csv"))]
        track = [(float(r["t_s"]), float(r["error_m"])) for r in read_csv(os.path.join(path, "tracking.csv"))]
        # Rows far off the reference (a rogue's implausible odometry, which the recorder also logs) are
        # kept out of the error when the caller says what is implausible.
        lim = max_plausible_error_m
        self.polluted = sum(1 for _, e in track if lim is not None and e > lim)
        self.track = sorted(((t, e) for t, e in track if lim is None or e <= lim), key=lambda x: x[0])
        self.att = [(float(r["t_s"]), r) for r in read_csv(os.path.join(path, "attitude_command.csv"))]
        ref = read_csv(os.path.join(path, "reference.csv"))
        self.t_first_ref = float(ref[0]["t_s"]) if ref else None

    # -- clocks
    def wall_ns(self, t_s):
        return int(self.t0_ns + t_s * 1e9)

    def rel_s(self, wall_ns):
        return (wall_ns - self.t0_ns) / 1e9

    def span(self, t_from=-math.inf, t_to=math.inf):
        """Wall-clock window (ns) of [t_from, t_to] clipped to the recording."""
        ts = [t for t, _ in self.timing] + [t for t, _ in self.status] + [float(r["t_s"]) for r in self.odom[-1:]]
        lo = max(t_from, min(ts, default=0.0))
        hi = min(t_to, max(ts, default=0.0))
        return self.wall_ns(lo), self.wall_ns(hi)

    # -- settle (the recorder's ramp-in: settle_s after the first reference)
    @property
    def settle_s(self):
        return num((self.summary or {}).get("tracking", {}).get("settle_s", 6.0))

    def t_settled(self):
        return (self.t_first_ref if self.t_first_ref is not None else 0.0) + self.settle_s

    def track_after(self, t_from):
        return [(t, e) for t, e in self.track if t >= t_from]

    # -- command gaps: between consecutive loop-timing rows (one per accepted command)
    def gaps(self, t_from=-math.inf, t_to=math.inf):
        """[(gap_ms, t_a, t_b)] for consecutive commands whose gap overlaps [t_from, t_to]."""
        return [((b[0] - a[0]) * 1e3, a[0], b[0]) for a, b in zip(self.timing, self.timing[1:])
                if b[0] >= t_from and a[0] <= t_to]

    def command_before(self, t):
        before = [tt for tt, _ in self.timing if tt <= t]
        return before[-1] if before else None

    def command_after(self, t):
        return next((tt for tt, _ in self.timing if tt > t), None)

    # -- relay states
    def episodes(self, t_from=-math.inf, t_to=math.inf):
        """[(state, t_start, t_end)] of the relay's state, from its status rows in the window; t_end is
        the first row of the next state (or the last row)."""
        out = []
        for t, r in self.status:
            if t < t_from or t > t_to:
                continue
            st = r["state"]
            if out and out[-1][0] == st:
                out[-1][2] = t
            else:
                if out:
                    out[-1][2] = t
                out.append([st, t, t])
        return [tuple(e) for e in out]

    def window(self, t_from, t_to):
        """The figures of a fault's window: largest command gap, max/RMS error, relay states (in order),
        final state, controllers played, recovery time, and the sample counts behind them."""
        w = {}
        gaps = self.gaps(t_from, t_to)
        w["gap_ms"] = max(g for g, _, _ in gaps) if gaps else math.inf
        w["gap_at"] = max(gaps)[1] if gaps else None
        w["n_commands"] = sum(1 for t, _ in self.timing if t_from <= t <= t_to)
        errs = [(e, t) for t, e in self.track if t_from <= t <= t_to]
        w["n_track"] = len(errs)
        w["max_error_m"] = max(errs)[0] if errs else math.nan
        w["max_error_at"] = max(errs)[1] if errs else None
        w["rms_error_m"] = math.sqrt(sum(e * e for e, _ in errs) / len(errs)) if errs else math.nan
        w["states"] = [st for st, _, _ in self.episodes(t_from, t_to)]
        rows = [r for t, r in self.status if t_from <= t <= t_to]
        w["n_status"] = len(rows)
        w["final_state"] = rows[-1]["state"] if rows else "?"
        w["first"], w["last"] = (rows[0], rows[-1]) if rows else ({}, {})
        w["controllers"] = sorted({r["active_controller"] for r in rows if r["active_controller"]})
        left, back = None, None  # from t_from until NOMINAL again after having left it
        for t, r in self.status:
            if t < t_from or t > t_to:
                continue
            if r["state"] != "NOMINAL" and left is None:
                left = t
            if left is not None and r["state"] == "NOMINAL":
                back = t
                break
        w["recovery_s"] = (back - t_from) if back is not None else (0.0 if left is None else math.inf)
        return w

    def delta(self, t_from, t_to, column):
        rows = [r for t, r in self.status if t_from <= t <= t_to]
        return int(rows[-1][column]) - int(rows[0][column]) if len(rows) >= 2 else 0
