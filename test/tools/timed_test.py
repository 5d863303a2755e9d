#!/usr/bin/env python3
"""Runs one timed test beside the host-stall monitor, and flies it once more when it stalled.

  timed_test.py --name NAME [--monitor EXE] [--log-dir DIR] [--summary FILE] [--attempt-timeout S]
                [--threshold-ms MS] -- CMD [ARGS...]

Starts edgefly-stall-monitor (its file: LOG_DIR/NAME.attemptK.jsonl), exports EDGEFLY_STALL_LOG=<that
file>, EDGEFLY_STALL_REPORT=<its .stalls file> and EDGEFLY_TEST_SUMMARY to CMD, runs CMD, stops the
monitor. CMD's exit code
follows the protocol of every verdict and test script:
  0 pass; 1 FAIL; 3 STALL (every failed check was a timing check whose window overlapped a measured
  stall; the verdict wrote its STALL lines to EDGEFLY_STALL_REPORT); 77 SKIP.
On 3 the runner prints `STALL: NAME: <check>, <the stall>` for each, appends them to the run's summary
($EDGEFLY_TEST_SUMMARY, else --summary) and runs CMD once more: that attempt's 0 passes (the STALL
stays counted), its 1 fails, and a second 3 fails too ("stalled twice: not judged"). A 1 is never
retried; nor is anything else. A 3 without STALL lines is a broken verdict: a FAIL. An attempt that
overruns --attempt-timeout is stopped (SIGTERM, then SIGKILL) and fails.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXIT_PASS, EXIT_FAIL, EXIT_STALL, EXIT_SKIP = 0, 1, 3, 77
STOP_GRACE_S = 15


def say(msg):
    print(f"timed_test: {msg}", flush=True)


def summary_line(path, line):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "a") as f:
        f.write(line + "\n")


def stop(proc, grace_s):
    if proc.poll() is not None:
        return proc.returncode
    proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


class Attempt:
    def __init__(self, args, k):
        self.args, self.k = args, k
        base = os.path.join(args.log_dir, f"{args.name}.attempt{k}")
        self.stall_log, self.report = base + ".jsonl", base + ".stalls"
        for p in (self.stall_log, self.report):
            if os.path.exists(p):
                os.remove(p)

    def run(self):
        a = self.args
        budget = a.attempt_timeout
        monitor = subprocess.Popen([a.monitor, "--out", self.stall_log, "--duration-s", str(budget + 60),
                                    "--threshold-ms", str(a.threshold_ms)])
        # The header is written before the samplers start: wait for it, so the test never runs unwatched.
        end = time.time() + 10
        while time.time() < end and not (os.path.exists(self.stall_log) and os.path.getsize(self.stall_log) > 0):
            if monitor.poll() is not None:
                say(f"FAIL: the stall monitor exited ({monitor.returncode}) before it wrote its header")
                return EXIT_FAIL
            time.sleep(0.02)
        env = dict(os.environ, EDGEFLY_STALL_LOG=self.stall_log, EDGEFLY_STALL_REPORT=self.report,
                   EDGEFLY_TEST_SUMMARY=a.summary)
        say(f"{a.name}: attempt {self.k}, stall monitor -> {self.stall_log}")
        child = subprocess.Popen(a.cmd, env=env)
        try:
            rc = child.wait(timeout=budget)
        except subprocess.TimeoutExpired:
            say(f"FAIL: {a.name}: attempt {self.k} overran its {budget} s; stopping it")
            stop(child, STOP_GRACE_S)
            rc = EXIT_FAIL
        finally:
            if child.poll() is None:
                stop(child, STOP_GRACE_S)
            stop(monitor, 10)
        return rc

    def stalls(self):
        if not os.path.exists(self.report):
            return []
        with open(self.report) as f:
            return [json.loads(line) for line in f if line.strip()]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--name", required=True)
    ap.add_argument("--monitor", default=os.path.join(os.environ.get("EDGEFLY_BIN", os.path.join(ROOT, "build", "bin")),
                                                      "edgefly-stall-monitor"))
    ap.add_argument("--log-dir", default=os.path.join(ROOT, "build", "Testing", "stalls"))
    ap.add_argument("--summary", default=os.path.join(ROOT, "build", "Testing", "edgefly-summary.txt"))
    ap.add_argument("--attempt-timeout", type=float, default=600.0)
    ap.add_argument("--threshold-ms", type=float, default=2.0)
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    if a.cmd and a.cmd[0] == "--":
        a.cmd = a.cmd[1:]
    if not a.cmd:
        ap.error("no command after --")
    if not os.access(a.monitor, os.X_OK):
        say(f"FAIL: {a.monitor} is not an executable (build edgefly-stall-monitor, or pass --monitor)")
        return EXIT_FAIL
    a.summary = os.environ.get("EDGEFLY_TEST_SUMMARY") or a.summary
    os.makedirs(a.log_dir, exist_ok=True)
    # ctest stops a test by SIGTERM/SIGKILL: end the attempt's processes with us.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))

    for k in (1, 2):
        att = Attempt(a, k)
        rc = att.run()
        if rc != EXIT_STALL:
            if k == 2 and rc == EXIT_PASS:
                say(f"{a.name}: passed on the second attempt (the first one's STALL stays in {a.summary})")
            return rc
        found = att.stalls()
        if not found:
            say(f"FAIL: {a.name}: exit 3 (STALL) but no STALL lines in {att.report}: a verdict must name its stalls")
            return EXIT_FAIL
        for s in found:
            line = f"STALL: {a.name}: {s['check']}, {s['stall']}"
            print(line, flush=True)
            summary_line(a.summary, line + (" (attempt 1: flown once more)" if k == 1 else " (attempt 2)"))
        if k == 2:
            msg = f"FAIL: {a.name}: stalled twice: not judged"
            print(msg, flush=True)
            summary_line(a.summary, msg)
            return EXIT_FAIL
        say(f"{a.name}: every failure overlapped a measured host stall: flying it once more")
    return EXIT_FAIL


if __name__ == "__main__":
    sys.exit(main())
