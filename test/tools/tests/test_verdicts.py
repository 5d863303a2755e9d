"""Unit tests of verdicts.py (the shell tests' own verdicts and tables) on fake run folders: each
verdict passes on good figures and fails, with exit 1 and the FAIL line, on one bad figure."""
import copy
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from test_stalls import TMP  # noqa: E402

VERDICTS = os.path.join(HERE, "..", "verdicts.py")


def run_verdicts(*args):
    p = subprocess.run([sys.executable, VERDICTS, *args], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def folder(files):
    """A run folder holding {name: JSON-able content}."""
    d = tempfile.mkdtemp(prefix="fake-run-", dir=TMP)
    for name, content in files.items():
        with open(os.path.join(d, name), "w") as f:
            json.dump(content, f)
    return d


def summary(rtt_p99_ms=0.8, rms_m=0.0136, samples=3330, topic="ground_truth/odometry"):
    return {"timing": {"rtt_ms": {"p99": rtt_p99_ms, "median": 0.4, "count": 2000}},
            "tracking": {"odometry_topic": topic, "rms_error_after_ramp_m": rms_m, "samples": samples}}


LINK = {"uplink": {"delay_spikes": 30, "lost_in_burst": 20}, "downlink": {"delay_spikes": 28, "lost_in_burst": 29}}

FIT = {"solver": {"usable": True, "report": "Termination: CONVERGENCE"},
       "residual_rms": {"horizon": {"before": {"vx_mps": 0.0051, "vy_mps": 0.0048},
                                    "after": {"vx_mps": 0.00005, "vy_mps": 0.00008}}},
       "parameters": {name: {"key": f"model.{name}", "initial": init, "identified": ident, "stddev": 2e-5}
                      for name, init, ident in (("roll_gain", 1.0, 0.9986), ("pitch_gain", 1.0, 0.997),
                                                ("roll_time_constant_s", 0.1, 0.0894),
                                                ("pitch_time_constant_s", 0.1, 0.09), ("thrust_scale", 1.0, 1.0007))}}


class RealisticLink(unittest.TestCase):
    def test_realistic_link_passes(self):
        code, out = run_verdicts("realistic-link", folder({"summary.json": summary(), "link_emulator.json": LINK}))
        self.assertEqual(code, 0, out)
        self.assertIn("  ok   delay spikes drawn (both directions): 58 (> 0: the heavy tail is on)", out)
        self.assertIn("  ok   samples lost in bursts: 49 (> 0: the Gilbert-Elliott chain is on)", out)
        self.assertIn("  ok   tracking scored on: ground_truth/odometry (== ground_truth/odometry)", out)

    def test_no_loss_bursts_fails(self):
        link = copy.deepcopy(LINK)
        link["uplink"]["lost_in_burst"] = link["downlink"]["lost_in_burst"] = 0
        code, out = run_verdicts("realistic-link", folder({"summary.json": summary(), "link_emulator.json": link}))
        self.assertEqual(code, 1, out)
        self.assertIn("  FAIL samples lost in bursts: 0 (> 0: the Gilbert-Elliott chain is on)", out)
        self.assertIn("  ok   delay spikes drawn", out)

    def test_scored_on_the_estimate_fails(self):
        code, out = run_verdicts("realistic-link", folder({"summary.json": summary(topic="odometry"),
                                                           "link_emulator.json": LINK}))
        self.assertEqual(code, 1, out)
        self.assertIn("  FAIL tracking scored on: odometry (== ground_truth/odometry)", out)


class Identify(unittest.TestCase):
    def runs(self, fit=FIT, a=None, b=None):
        return (folder({"identify.json": fit, "summary.json": a or summary()}),
                folder({"summary.json": b or summary(rms_m=0.0056, samples=3331)}))

    def test_identified_model_passes(self):
        code, out = run_verdicts("identify", *self.runs())
        self.assertEqual(code, 0, out)
        self.assertNotIn("FAIL", out)
        self.assertIn("  ok   roll_gain within [0.8, 1.2]", out)
        self.assertIn("  ok   pitch_time_constant_s within [0.05, 0.2] s", out)
        self.assertIn("  ok   default run: RTT p99 0.8 ms <= 20 (else the host is overloaded and the comparison is void)", out)
        self.assertIn("  ok   RMS tracking error after ramp: default 0.0136 m, identified 0.0056 m (<= 1.05 x + 5 mm)", out)
        self.assertIn("       model.thrust_scale                  1.0000 ->    1.0007 (+- 2e-05)", out)

    def test_thrust_scale_out_of_range_fails(self):
        fit = copy.deepcopy(FIT)
        fit["parameters"]["thrust_scale"]["identified"] = 1.2
        code, out = run_verdicts("identify", *self.runs(fit=fit))
        self.assertEqual(code, 1, out)
        self.assertIn("  FAIL thrust_scale within [0.9, 1.1]", out)

    def test_worse_tracking_fails(self):
        code, out = run_verdicts("identify", *self.runs(b=summary(rms_m=0.03)))
        self.assertEqual(code, 1, out)
        self.assertIn("  FAIL RMS tracking error after ramp: default 0.0136 m, identified 0.0300 m", out)

    def test_overloaded_host_voids_the_comparison(self):
        code, out = run_verdicts("identify", *self.runs(b=summary(rtt_p99_ms=25.0, rms_m=0.0056)))
        self.assertEqual(code, 1, out)
        self.assertIn("  FAIL identified run: RTT p99 25.0 ms <= 20", out)


def mpc_log(line):
    d = tempfile.mkdtemp(prefix="fake-mpc-log-", dir=TMP)
    path = os.path.join(d, "mpc.log")
    with open(path, "w") as f:
        f.write("02:23:26.697 info [mpc] inputs arrived: solving at up to 100 Hz (in the DDS receive thread)\n")
        if line:
            f.write(f"02:23:38.000 info [mpc] {line}\n")
    return path


DONE = ("done: 2790 solves, 0 safe plans; relay feedback: {taken} statuses taken, {refused} refused; {with_} solves "
        "predicted with it, {without} without (none fresh: delay.feedback_max_age_s)")


class MpcFeedback(unittest.TestCase):
    def test_feedback_used_passes(self):
        code, out = run_verdicts("mpc-feedback", mpc_log(DONE.format(taken=560, refused=0, with_=2787, without=3)))
        self.assertEqual(code, 0, out)
        self.assertIn("ok   solves predicted with the relay's feedback: 2787 of 2790", out)

    def test_feedback_missing_fails(self):  # e.g. the MPC could not subscribe the relay's status
        code, out = run_verdicts("mpc-feedback", mpc_log(DONE.format(taken=0, refused=0, with_=0, without=2790)))
        self.assertEqual(code, 1, out)
        self.assertIn("FAIL samples: relay statuses taken as feedback: 0", out)

    def test_no_done_line_fails(self):  # an MPC killed before its summary, or an older binary
        code, out = run_verdicts("mpc-feedback", mpc_log(""))
        self.assertEqual(code, 1, out)
        self.assertIn("FAIL samples: edgefly-mpc 'done:' lines: 0", out)


class Tables(unittest.TestCase):
    def test_strip_key(self):
        d = tempfile.mkdtemp(dir=TMP)
        src, dst = os.path.join(d, "in.yaml"), os.path.join(d, "out.yaml")
        with open(src, "w") as f:
            f.write("rate_hz: 100\nmodel: {thrust_scale: 1.0}\nhorizon: 20\n")
        self.assertEqual(run_verdicts("strip-key", src, dst, "model")[0], 0)
        with open(dst) as f:
            self.assertEqual(f.read(), "rate_hz: 100\nhorizon: 20\n")
        code, out = run_verdicts("strip-key", dst, os.path.join(d, "again.yaml"), "model")
        self.assertEqual(code, 1)
        self.assertIn("has no model block: this test's premise changed", out)

    def test_flatten(self):
        d = folder({"summary.json": {"relay": {"final_state": "NOMINAL", "state_sequence": ["WAIT", "NOMINAL"]},
                                     "x": None}})
        code, out = run_verdicts("flatten", os.path.join(d, "summary.json"))
        self.assertEqual(code, 0, out)
        self.assertEqual(out.splitlines(), ["relay.final_state\tNOMINAL", 'relay.state_sequence\t["WAIT", "NOMINAL"]',
                                            "x\tNone"])


if __name__ == "__main__":
    unittest.main()
