"""Unit tests of the stall rule (test/tools/stalls.py) on fake monitor files."""
import atexit
import json
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import stalls  # noqa: E402

S = 1_000_000_000
MS = 1_000_000
T0 = 1_700_000_000 * S  # the monitor's start on the wall clock
TMP = tempfile.mkdtemp(prefix="edgefly-stalls-test-")
atexit.register(shutil.rmtree, TMP, ignore_errors=True)


def monitor_file(stall_list, prioritized=True, covered_s=60.0, partial_line=False, end=True):
    """A monitor file: header at T0, stalls [(cpu, start_s, length_ms)], a heartbeat at covered_s."""
    fd, path = tempfile.mkstemp(suffix=".jsonl", dir=TMP)
    with os.fdopen(fd, "w") as f:
        f.write(json.dumps({"type": "header", "prioritized": prioritized, "policy": "SCHED_FIFO 99" if prioritized
                            else "SCHED_OTHER", "cpus": [0, 1], "threshold_ms": 2.0, "start_realtime_ns": T0,
                            "start_monotonic_ns": 5 * S}) + "\n")
        for cpu, start_s, length_ms in stall_list:
            a = T0 + int(start_s * S)
            f.write(json.dumps({"type": "stall", "cpu": cpu, "start_realtime_ns": a, "end_realtime_ns": a + int(length_ms * MS),
                                "length_ms": length_ms}) + "\n")
        f.write(json.dumps({"type": "steal", "t_realtime_ns": T0 + int(covered_s * S), "interval_s": 1.0, "total_ms": 0.0,
                            "per_cpu_ms": {}}) + "\n")
        if end:
            f.write(json.dumps({"type": "end", "t_realtime_ns": T0 + int(covered_s * S), "reason": "signal"}) + "\n")
        if partial_line:
            f.write('{"type": "stall", "cpu": 0, "start_realt')
    return path


def w(a_s, b_s):
    return (T0 + int(a_s * S), T0 + int(b_s * S))


class MonitorFile(unittest.TestCase):
    def test_reads_header_stalls_and_ignores_a_line_being_written(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0), (1, 20.0, 3.0)], partial_line=True, end=False))
        self.assertTrue(m.prioritized)
        self.assertEqual(len(m.stalls), 2)
        self.assertAlmostEqual(m.stalls[0].length_ms, 25.0)
        self.assertEqual(m.covered_until_ns, T0 + 60 * S)

    def test_a_file_without_header_is_refused(self):
        fd, path = tempfile.mkstemp(dir=TMP)
        os.write(fd, b'{"type": "stall"}\n')
        os.close(fd)
        with self.assertRaises(ValueError):
            stalls.Monitor(path)

    def test_overlapping_keeps_only_stalls_of_the_minimum_length_inside_the_window(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0), (1, 10.5, 3.0), (0, 30.0, 50.0)]))
        self.assertEqual([s.start_ns for s in m.overlapping(*w(9.0, 11.0))], [T0 + 10 * S])
        self.assertEqual(m.overlapping(*w(11.0, 29.0)), [])
        # A stall that began before the window and reaches into it overlaps it.
        self.assertEqual(len(m.overlapping(*w(30.04, 31.0))), 1)

    def test_union_counts_simultaneous_stalls_on_two_cpus_once(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 20.0), (1, 10.010, 20.0)]))
        self.assertAlmostEqual(stalls.union_ms(m.stalls, *w(0, 60)), 30.0, places=3)
        self.assertAlmostEqual(stalls.union_ms(m.stalls, *w(10.005, 10.015)), 10.0, places=3)


class Judge(unittest.TestCase):
    def test_stall_inside_the_window_is_a_stall(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0)]))
        verdict, why = stalls.judge(m, w(9.9, 10.2))
        self.assertEqual(verdict, "STALL")
        self.assertIn("25.0 ms", why)

    def test_stall_outside_the_window_is_a_fail(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0)]))
        verdict, why = stalls.judge(m, w(12.0, 13.0))
        self.assertEqual(verdict, "FAIL")
        self.assertIn("no measured stall", why)

    def test_stall_shorter_than_the_minimum_is_a_fail(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, stalls.MIN_STALL_MS - 1.0)]))
        self.assertEqual(stalls.judge(m, w(9.9, 10.2))[0], "FAIL")

    def test_stall_must_cover_what_the_failure_needs(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0)]))
        self.assertEqual(stalls.judge(m, w(9.9, 10.2), need_ms=20.0)[0], "STALL")
        verdict, why = stalls.judge(m, w(9.9, 10.2), need_ms=40.0)
        self.assertEqual(verdict, "FAIL")
        self.assertIn("needs 40.0 ms", why)

    def test_no_monitor_means_fail(self):
        self.assertEqual(stalls.judge(None, w(0, 1))[0], "FAIL")

    def test_window_before_the_monitor_started_is_a_fail(self):
        m = stalls.Monitor(monitor_file([(0, 0.5, 25.0)]))
        verdict, why = stalls.judge(m, w(-1.0, 1.0))
        self.assertEqual(verdict, "FAIL")
        self.assertIn("after the window began", why)

    def test_window_past_the_file_is_a_fail_after_waiting(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0)], covered_s=10.5, end=False))
        stalls.COVERAGE_WAIT_S, saved = 0.3, stalls.COVERAGE_WAIT_S
        try:
            verdict, why = stalls.judge(m, w(9.0, 11.0))
        finally:
            stalls.COVERAGE_WAIT_S = saved
        self.assertEqual(verdict, "FAIL")
        self.assertIn("before the window's end", why)

    def test_unprioritized_monitor_says_so(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0)], prioritized=False))
        verdict, why = stalls.judge(m, w(9.9, 10.2))
        self.assertEqual(verdict, "STALL")
        self.assertIn("unprioritized", why)

    def test_explain_must_pass_too(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 25.0)]))
        self.assertEqual(stalls.judge(m, w(9.9, 10.2), explain=lambda _: (False, "p99 3 ms"))[0], "FAIL")
        self.assertEqual(stalls.judge(m, w(9.9, 10.2), explain=lambda _: (True, "p99 1 ms"))[0], "STALL")


class CycleRule(unittest.TestCase):
    def test_a_cycle_is_explained_when_the_stall_covers_its_excess(self):
        m = stalls.Monitor(monitor_file([(0, 10.0, 5.0)]))
        end = T0 + 10 * S + 6 * MS  # a 7 ms cycle from 9.999 s to 10.006 s holding the 5 ms stall
        self.assertTrue(stalls.cycle_explained(m, end, 7.0, 3.0))     # needs 4 ms
        self.assertFalse(stalls.cycle_explained(m, end, 7.0, 1.0))    # needs 6 ms
        self.assertFalse(stalls.cycle_explained(m, end + 20 * MS, 7.0, 3.0))  # the stall was before it
        self.assertFalse(stalls.cycle_explained(None, end, 7.0, 3.0))
        self.assertFalse(stalls.cycle_explained(m, end, 2.0, 3.0))    # under the limit: nothing to explain


class VerdictCodes(unittest.TestCase):
    def setUp(self):
        self.report = os.path.join(TMP, f"report-{self.id()}")
        os.environ["EDGEFLY_STALL_REPORT"] = self.report
        self.m = stalls.Monitor(monitor_file([(0, 10.0, 25.0)]))

    def tearDown(self):
        os.environ.pop("EDGEFLY_STALL_REPORT", None)

    def test_all_ok_is_0(self):
        v = stalls.Verdict(self.m, echo=False)
        v.check("a", 1, True, "x")
        self.assertEqual(v.finish(), 0)

    def test_timing_failure_over_a_stall_is_3_and_reported(self):
        v = stalls.Verdict(self.m, echo=False)
        v.check("gap", 80, False, "<= 50", timing=True, window=w(9.95, 10.1), need_ms=20)
        self.assertEqual(v.finish(), 3)
        with open(self.report) as f:
            lines = [json.loads(x) for x in f]
        self.assertEqual(lines[0]["check"], "gap")
        self.assertIn("25.0 ms", lines[0]["stall"])

    def test_non_timing_failure_is_never_rejudged(self):
        v = stalls.Verdict(self.m, echo=False)
        v.check("RMS", 0.5, False, "<= 0.1", window=w(9.95, 10.1))  # not timing: a stall in its window changes nothing
        self.assertEqual(v.checks[0].verdict, "FAIL")
        self.assertEqual(v.finish(), 1)
        self.assertFalse(os.path.exists(self.report))

    def test_one_fail_beside_a_stall_is_1(self):
        v = stalls.Verdict(self.m, echo=False)
        v.check("gap", 80, False, "<= 50", timing=True, window=w(9.95, 10.1))
        v.check("count", 0, False, ">= 1")
        self.assertEqual(v.finish(), 1)

    def test_timing_check_without_window_is_a_fail(self):
        v = stalls.Verdict(self.m, echo=False)
        v.check("gap", 80, False, "<= 50", timing=True)
        self.assertEqual(v.finish(), 1)

    def test_count_fails_below_its_minimum(self):
        v = stalls.Verdict(None, echo=False)
        self.assertFalse(v.count("rows", 0, 1))
        self.assertTrue(v.count("rows", 5, 5))

    def test_combined_codes(self):
        self.assertEqual(stalls.exit_code_of([0, 3, 0]), 3)
        self.assertEqual(stalls.exit_code_of([3, 1]), 1)
        self.assertEqual(stalls.exit_code_of([0, 2]), 1)
        self.assertEqual(stalls.exit_code_of([0, 0]), 0)


if __name__ == "__main__":
    unittest.main()
