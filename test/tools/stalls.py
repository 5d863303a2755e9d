"""The rule that tells a host stall from a fault, in one place. Used by every verdict of a timed test
(check_run.py, resilience.py, the shell tests through check_run.py) and by the loop benchmark.

A timed test runs beside edgefly-stall-monitor (test/tools/timed_test.py starts it and exports
EDGEFLY_STALL_LOG, the monitor's JSON-lines file; its format is in test/tools/stall_monitor/main.cpp).
A verdict is a list of checks. Each check says whether it is a *timing* check (a bound on time:
an RTT percentile, a command gap, relay states that a late command causes, the timing of the
failsafe, the error right after a gap) and, if so, the window of wall-clock time in which a stall
would have to fall to explain its failure. Then:
  - a check that passed is `ok`;
  - a failed non-timing check (RMS tracking, counts, final altitude, ...) is `FAIL`, never re-judged;
  - a failed timing check is `STALL` when the monitor measured a stall of at least MIN_STALL_MS that
    overlaps its window (and, when the check says how much time its failure needs explained, at least
    that much stall inside the window), else `FAIL`. No monitor, or a monitor that did not cover the
    window, means `FAIL`: a timing failure is a stall only when a stall was measured.
The verdict's exit code: 0 every check ok, 1 any FAIL, 3 every failed check a STALL (the runner flies
it once more), and the STALL lines go to $EDGEFLY_STALL_REPORT for the runner's summary.
"""
import json
import math
import os
import sys
import time

# A stall shorter than one period of the 100 Hz loop (10 ms) delays at most one cycle by less than a
# period; none of the suite's timing bounds is that tight (the tightest: a 3 ms RTT in the benchmark,
# which has its own rule below; in the tests 10-20 ms RTT p99, 50 ms before COAST, 100-200 ms command
# gaps, tens of ms on the failsafe's timing). So a shorter stall cannot explain a timing failure. At
# SCHED_FIFO 99, two nice-0 busy loops beside the monitor gave oversleeps of at most 9.8 ms on this VM
# (docs/testing.md), so ordinary load inside the VM stays below it.
MIN_STALL_MS = 10.0
# How long a verdict waits for the monitor's file to reach the end of a window (the monitor appends
# every 50 ms and writes a heartbeat every second).
COVERAGE_WAIT_S = 3.0


class Stall:
    def __init__(self, cpu, start_ns, end_ns):
        self.cpu, self.start_ns, self.end_ns = cpu, start_ns, end_ns

    @property
    def length_ms(self):
        return (self.end_ns - self.start_ns) / 1e6

    def overlap_ns(self, t0_ns, t1_ns):
        return max(0, min(self.end_ns, t1_ns) - max(self.start_ns, t0_ns))

    def describe(self):
        return f"stall of {self.length_ms:.1f} ms at {wall_text(self.start_ns)} (CPU {self.cpu})"


def wall_text(ns):
    """A wall-clock stamp as the logs print it: HH:MM:SS.mmm (UTC)."""
    return time.strftime("%H:%M:%S", time.gmtime(ns / 1e9)) + f".{int(ns % 1_000_000_000) // 1_000_000:03d}"


class Monitor:
    """One monitor file: its header, its stalls, its steal samples, how far it reaches in time."""

    def __init__(self, path):
        self.path = path
        self.header, self.end, self.stalls, self.steal = None, None, [], []
        self.covered_until_ns = 0
        self.reload()

    def reload(self):
        self.header, self.end, self.stalls, self.steal = None, None, [], []
        with open(self.path) as f:
            for line in f:
                if not line.endswith("\n"):
                    break  # the monitor is writing this line right now
                j = json.loads(line)
                kind = j.get("type")
                if self.header is None and kind != "header":
                    break  # not a monitor file: refused below
                if kind == "header":
                    self.header = j
                    self.covered_until_ns = j["start_realtime_ns"]
                elif kind == "stall":
                    self.stalls.append(Stall(j["cpu"], j["start_realtime_ns"], j["end_realtime_ns"]))
                    self.covered_until_ns = max(self.covered_until_ns, j["end_realtime_ns"])
                elif kind == "steal":
                    self.steal.append(j)
                    self.covered_until_ns = max(self.covered_until_ns, j["t_realtime_ns"])
                elif kind == "end":
                    self.end = j
                    self.covered_until_ns = max(self.covered_until_ns, j["t_realtime_ns"])
        if self.header is None:
            raise ValueError(f"{self.path}: no header line (not an edgefly-stall-monitor file?)")

    @property
    def prioritized(self):
        return bool(self.header.get("prioritized"))

    @property
    def start_ns(self):
        return self.header["start_realtime_ns"]

    def wait_covered(self, t_ns, wait_s=COVERAGE_WAIT_S):
        """True once the file reaches t_ns (reloading while a running monitor catches up)."""
        end = time.time() + wait_s
        while self.covered_until_ns < t_ns and self.end is None and time.time() < end:
            time.sleep(0.2)
            self.reload()
        return self.covered_until_ns >= t_ns

    def overlapping(self, t0_ns, t1_ns, min_ms=MIN_STALL_MS):
        return [s for s in self.stalls if s.length_ms >= min_ms and s.overlap_ns(t0_ns, t1_ns) > 0]

    def steal_ms(self, t0_ns, t1_ns):
        """Steal time reported by the samples that end inside [t0, t1] (1 s resolution)."""
        return sum(s["total_ms"] for s in self.steal if t0_ns <= s["t_realtime_ns"] <= t1_ns + 1_000_000_000)


def union_ms(stalls, t0_ns, t1_ns):
    """Time inside [t0, t1] during which at least one CPU was stalled."""
    spans = sorted((max(s.start_ns, t0_ns), min(s.end_ns, t1_ns)) for s in stalls)
    total, cur0, cur1 = 0, None, None
    for a, b in spans:
        if b <= a:
            continue
        if cur1 is None or a > cur1:
            if cur1 is not None:
                total += cur1 - cur0
            cur0, cur1 = a, b
        else:
            cur1 = max(cur1, b)
    if cur1 is not None:
        total += cur1 - cur0
    return total / 1e6


def load_monitor(path=None):
    """The monitor of this run ($EDGEFLY_STALL_LOG unless a path is given), or None without one."""
    path = path or os.environ.get("EDGEFLY_STALL_LOG")
    if not path:
        return None
    return Monitor(path)


def judge(monitor, window, need_ms=0.0, explain=None):
    """(verdict, why) for a failed timing check whose window is (t0_ns, t1_ns) on the wall clock.
    need_ms: how much of the window stalls must cover to explain the failure (e.g. a gap's excess
    over its bound); the longest stall must also be >= MIN_STALL_MS. explain: for a check over many
    samples (a percentile), explain(monitor) -> (passes without the stalled samples, text)."""
    if monitor is None:
        return "FAIL", "no stall monitor ran (EDGEFLY_STALL_LOG unset): a timing failure is a FAIL"
    t0, t1 = window
    if t0 < monitor.start_ns:
        return "FAIL", f"the stall monitor started at {wall_text(monitor.start_ns)}, after the window began"
    if not monitor.wait_covered(t1):
        return "FAIL", f"the stall monitor's file ends at {wall_text(monitor.covered_until_ns)}, before the window's end"
    hits = monitor.overlapping(t0, t1)
    if not hits:
        longest = max((s.length_ms for s in monitor.stalls if s.overlap_ns(t0, t1) > 0), default=0.0)
        return "FAIL", (f"no measured stall >= {MIN_STALL_MS:g} ms in the window {wall_text(t0)}..{wall_text(t1)}"
                        f" (longest there: {longest:.1f} ms)")
    covered = union_ms(monitor.stalls, t0, t1)
    longest = max(hits, key=lambda s: s.length_ms)
    if covered < need_ms:
        return "FAIL", (f"measured stalls cover {covered:.1f} ms of the window, the failure needs {need_ms:.1f} ms "
                        f"explained (longest: {longest.describe()})")
    extra = ""
    if explain is not None:
        passes, text = explain(monitor)
        if not passes:
            return "FAIL", f"{text}: the failure stands without the stalled samples (longest: {longest.describe()})"
        extra = f"; {text}"
    note = "" if monitor.prioritized else " (unprioritized monitor: may be load inside the VM, not the host)"
    return "STALL", longest.describe() + extra + note


def cycle_explained(monitor, t_end_ns, rtt_ms, limit_ms):
    """A loop cycle that ended at t_end_ns after rtt_ms, over limit_ms: explained by the host when the
    measured stalls (any length over the monitor's threshold) inside the cycle cover its excess over
    the limit, i.e. without them it would have met the limit. The loop benchmark's rule for "cycles
    over 3 ms not explained by a host stall"; also how an RTT percentile is re-judged."""
    if monitor is None or rtt_ms <= limit_ms:
        return False
    t0 = t_end_ns - int(rtt_ms * 1e6)
    near = [s for s in monitor.stalls if s.overlap_ns(t0, t_end_ns) > 0]
    return bool(near) and union_ms(near, t0, t_end_ns) >= rtt_ms - limit_ms


class Check:
    def __init__(self, name, value, ok, bound, timing=False, window=None, need_ms=0.0):
        self.name, self.value, self.ok, self.bound = name, value, bool(ok), bound
        self.timing, self.window, self.need_ms = bool(timing), window, need_ms
        self.verdict = "ok" if self.ok else "FAIL"
        self.why = ""

    def line(self):
        tag = {"ok": "ok  ", "FAIL": "FAIL", "STALL": "STALL"}[self.verdict]
        kind = " [timing]" if self.timing else ""
        why = f" -- {self.why}" if self.why else ""
        return f"  {tag} {self.name}: {self.value} ({self.bound}){kind}{why}"


class Verdict:
    """The checks of one verdict, judged against the monitor; prints one line per check."""

    def __init__(self, monitor=None, label="", echo=True):
        self.monitor, self.label, self.checks, self.echo = monitor, label, [], echo

    def check(self, name, value, ok, bound, timing=False, window=None, need_ms=0.0, explain=None):
        c = Check(name, value, ok, bound, timing, window, need_ms)
        if not c.ok and timing:
            if window is None:
                c.verdict, c.why = "FAIL", "timing check without a window: not re-judged"
            else:
                c.verdict, c.why = judge(self.monitor, window, need_ms, explain)
        self.checks.append(c)
        if self.echo:
            print(c.line(), flush=True)
        return c.ok

    def count(self, name, n, minimum):
        """A sample count before a bound: a verdict on fewer samples than stated says nothing."""
        return self.check(f"samples: {name}", n, n >= minimum, f">= {minimum}")

    def failed(self):
        return [c for c in self.checks if c.verdict != "ok"]

    def code(self):
        bad = self.failed()
        if not bad:
            return 0
        return 3 if all(c.verdict == "STALL" for c in bad) else 1

    def finish(self, who="check_run"):
        """Prints the tally, reports the STALLs to the runner, returns the exit code (0/1/3)."""
        bad = self.failed()
        stalls = [c for c in bad if c.verdict == "STALL"]
        code = self.code()
        print(f"{who}: {len(self.checks)} checks, {len(bad) - len(stalls)} FAIL, {len(stalls)} STALL"
              + (" (every failure overlaps a measured host stall: exit 3)" if code == 3 else ""), flush=True)
        if code == 3:
            report(who + (f" {self.label}" if self.label else ""), [(c.name, c.why) for c in stalls])
        return code


def report(who, items):
    """Appends STALL lines (check, explanation) to $EDGEFLY_STALL_REPORT for the runner."""
    path = os.environ.get("EDGEFLY_STALL_REPORT")
    for name, why in items:
        print(f"STALL: {who}: {name}, {why}", flush=True)
        if path:
            with open(path, "a") as f:
                f.write(json.dumps({"who": who, "check": name, "stall": why}) + "\n")


def summary_line(line):
    """Prints a line and appends it to the run-wide summary ($EDGEFLY_TEST_SUMMARY, which
    test/tools/timed_test.py exports; scripts/run-tests prints and counts its STALL lines)."""
    print(line, flush=True)
    path = os.environ.get("EDGEFLY_TEST_SUMMARY")
    if path:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "a") as f:
            f.write(line + "\n")


def exit_code_of(verdicts):
    """Combines verdicts (e.g. one per vehicle): 1 if any FAIL, 3 if all failures are STALLs."""
    codes = [v if isinstance(v, int) else v.code() for v in verdicts]
    if any(c not in (0, 3) for c in codes):
        return 1
    return 3 if 3 in codes else 0


def main(argv):
    """stalls.py FILE [T0_NS T1_NS]: prints the monitor's header and the stalls (in the window)."""
    if len(argv) < 2:
        print(__doc__)
        return 2
    m = Monitor(argv[1])
    t0, t1 = (int(argv[2]), int(argv[3])) if len(argv) >= 4 else (0, math.inf)
    print(f"{argv[1]}: {m.header.get('policy')}{'' if m.prioritized else ' (unprioritized)'}, "
          f"CPUs {m.header.get('cpus')}, threshold {m.header.get('threshold_ms')} ms, "
          f"{len(m.stalls)} stalls, covers {wall_text(m.start_ns)}..{wall_text(m.covered_until_ns)}")
    for s in m.stalls:
        if s.overlap_ns(t0, t1) > 0:
            print("  " + s.describe())
    if m.end:
        print(f"  end: {m.end.get('reason')}, own CPU {m.end.get('cpu_pct_of_one_core', 0):.2f} % of one core")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
