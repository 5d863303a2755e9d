"""Unit tests of scripts/report's split lines (the T_ttre / T_tter split beside what the link emulator
really imposed) on fake run folders: the exact split sits on the link's delays, the estimated one is off
by about half the link's asymmetry, a run without the emulator gives no line, and an empty statistic
stops the report instead of reading as 0."""
import importlib.machinery
import importlib.util
import json
import os
import tempfile
import unittest

from test_stalls import TMP

HERE = os.path.dirname(os.path.abspath(__file__))
_loader = importlib.machinery.SourceFileLoader("edgefly_report", os.path.join(HERE, "..", "..", "..", "scripts", "report"))
_spec = importlib.util.spec_from_loader("edgefly_report", _loader)
report = importlib.util.module_from_spec(_spec)
_loader.exec_module(report)


def stat(median, count=2000):
    return {"count": count, "median": median if count else None, "mean": median if count else None}


def run_folder(ttre, tter, label, link=(14.3, 17.4), count=2000):
    d = tempfile.mkdtemp(prefix="fake-run-", dir=TMP)
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"timing": {"t_ttre_ms": stat(ttre, count), "t_tter_ms": stat(tter, count), "split": {"label": label}}}, f)
    if link:
        with open(os.path.join(d, "link_emulator.json"), "w") as f:
            json.dump({"uplink": {"topics": {"odometry": stat(link[0])}},
                       "downlink": {"topics": {"mpc/command": stat(link[1])}}}, f)
    return d


class SplitLines(unittest.TestCase):
    def test_exact_and_estimated_split_beside_the_link(self):
        exact = run_folder(14.6, 17.6, "exact (one clock)")
        estimated = run_folder(16.4, 15.8, "estimated, assumes a symmetric link")
        lines = report.split_lines([exact, estimated], ["wifi", "wifi-2clocks"])
        self.assertEqual(len(lines), 2)
        self.assertIn("wifi (exact (one clock)): T_ttre median 14.60 ms vs the link's odometry delay 14.30 ms (+0.30)", lines[0])
        self.assertIn("T_tter median 15.80 ms vs the link's command delay 17.40 ms (-1.60)", lines[1])
        self.assertIn("half the link's asymmetry 1.55 ms", lines[1])

    def test_the_estimated_offset_is_read_from_the_100th_command_on(self):
        run = run_folder(16.4, 15.8, "estimated, assumes a symmetric link")
        with open(os.path.join(run, "loop_timing.csv"), "w") as f:
            f.write("t_s,clock_offset_ms,offset_exact\n")
            for i in range(100):  # the filter's first window: off, and not read
                f.write(f"{i * 0.01},-4990.0,0\n")
            for i, v in enumerate([-5001.0, -5002.0, -5000.0, float("nan")]):
                f.write(f"{1 + i * 0.01},{v},0\n")
        line = report.split_lines([run], ["wifi-2clocks"])[0]
        self.assertIn("estimated clock offset median -5001.00 ms (-5002.00 .. -5000.00, 3 commands from the 100th)", line)
        # An exact split (one clock) has no estimate to report: the same rows marked exact give none.
        exact = run_folder(14.6, 17.6, "exact (one clock)")
        with open(os.path.join(exact, "loop_timing.csv"), "w") as f:
            f.write("t_s,clock_offset_ms,offset_exact\n" + "".join(f"{i * 0.01},0,1\n" for i in range(200)))
        self.assertNotIn("estimated clock offset", report.split_lines([exact], ["wifi"])[0])

    def test_a_run_without_the_emulator_gives_no_line(self):
        # The positive control is the test above: the same call with a link file gives a line.
        self.assertEqual(report.split_lines([run_folder(0.1, 0.1, "exact (one clock)", link=None)], ["loopback"]), [])

    def test_an_empty_statistic_stops_the_report(self):
        with self.assertRaises(SystemExit) as e:
            report.split_lines([run_folder(14.6, 17.6, "exact (one clock)", count=0)], ["empty"])
        self.assertIn("no sample", str(e.exception))


if __name__ == "__main__":
    unittest.main()
