"""Unit tests of check_run.py's verdicts on fake run folders: sample counts before bounds, empty sets,
timing checks re-judged against a fake stall monitor, the failsafe's order and timing."""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
import check_run  # noqa: E402
import stalls  # noqa: E402
from run_folder import RunFolder  # noqa: E402
from test_stalls import S, T0, TMP, monitor_file  # noqa: E402

CHECK_RUN = os.path.join(HERE, "..", "check_run.py")
FLIGHT_T0 = T0 + 5 * S  # the recorder's t0: 5 s after the monitor started


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def fake_run(duration_s=30.0, gaps=(), empty=False, rms=0.02, states=None, rtt_ms=0.6):
    """A run folder as edgefly-recorder writes it: 100 Hz odometry/tracking/commands, 20 Hz status.
    gaps: [(t_from, t_to)] with no command; states: [(t_from, state)] of the relay (default NOMINAL from 1 s)."""
    d = tempfile.mkdtemp(prefix="fake-run-", dir=TMP)
    n = 0 if empty else int(duration_s * 100)
    ts = [i / 100 for i in range(n)]
    write_csv(os.path.join(d, "odometry.csv"), ["t_s", "stamp_ns", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps",
                                                "roll_rad", "pitch_rad", "yaw_rad"],
              [[t, FLIGHT_T0 + int(t * S), 0, 0, 2.0, 0, 0, 0, 0, 0, 0] for t in ts])
    write_csv(os.path.join(d, "reference.csv"), ["t_s", "stamp_ns", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps",
                                                 "yaw_rad", "points"], [] if empty else [[0.5, 0, 0, 0, 2, 0, 0, 0, 0, 100]])
    write_csv(os.path.join(d, "tracking.csv"), ["t_s", "x_m", "y_m", "z_m", "x_ref_m", "y_ref_m", "z_ref_m", "error_m"],
              [[t, 0, 0, 2, 0, 0, 2, rms] for t in ts])
    cmd_ts = [t for t in ts if t >= 1.0 and not any(a < t < b for a, b in gaps)]
    write_csv(os.path.join(d, "loop_timing.csv"), ["t_s", "controller", "seq", "t_ttre_ms", "t_exec_ms", "t_tter_ms",
                                                   "rtt_ms", "solve_ms", "clock_offset_ms", "offset_exact"],
              [[t, "mpc", i, 0.2, 0.2, 0.2, rtt_ms, 0.1, 0, 1] for i, t in enumerate(cmd_ts)])
    states = states or [(0.0, "WAIT"), (1.0, "NOMINAL")]
    status = []
    for i in range(0 if empty else int(duration_s * 20)):
        t = i / 20
        st = [s for a, s in states if a <= t][-1]
        status.append([t, st, "mpc", i, 0, 0, 0, 0, 0, 0, 5.0])
    write_csv(os.path.join(d, "relay_status.csv"), ["t_s", "state", "active_controller", "accepted", "rejected_stale",
                                                    "rejected_order", "rejected_nonfinite", "rejected_range",
                                                    "rejected_coverage", "controller_switches", "last_command_rtt_ms"],
              status)
    seq = []
    for r in status:
        if not seq or seq[-1] != r[1]:
            seq.append(r[1])
    gap = max(((b - a) * 1e3 for a, b in zip(cmd_ts, cmd_ts[1:])), default=0.0)
    nan = None  # what nlohmann writes for NaN
    summary = {
        "duration_s": duration_s,
        "tracking": {"samples": n, "rms_error_after_ramp_m": nan if empty else rms, "max_error_after_ramp_m": nan if empty
                     else rms, "settle_s": 6.0},
        "timing": {"rtt_ms": {"count": len(cmd_ts), "p99": nan if empty else rtt_ms, "median": nan if empty else rtt_ms},
                   "commands_seen": len(cmd_ts), "commands_timed": len(cmd_ts),
                   "complete_chain_fraction": nan if empty else 1.0},
        "relay": {"accepted": len(cmd_ts), "final_state": status[-1][1] if status else "NONE", "state_sequence": seq,
                  "states_visited": sorted(set(seq)), "max_command_gap_ms": gap},
        "mpc": {"solves": len(cmd_ts)},
    }
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump(summary, f)
    return d


def check(run, *args, monitor=None):
    env = dict(os.environ)
    env.pop("EDGEFLY_STALL_LOG", None)
    env["EDGEFLY_STALL_REPORT"] = os.path.join(run, "stall-report")
    if monitor:
        env["EDGEFLY_STALL_LOG"] = monitor
    p = subprocess.run([sys.executable, CHECK_RUN, run, *args], capture_output=True, text=True, env=env)
    return p.returncode, p.stdout + p.stderr


LOOP = ["--rms-max", "0.10", "--chain-min", "0.99", "--rtt-p99-max", "20", "--final-state", "NOMINAL",
        "--states-exclude", "FALLBACK,LAND", "--min-commands", "1000"]


class SampleCounts(unittest.TestCase):
    def test_a_good_flight_passes(self):
        rc, out = check(fake_run(), *LOOP, "--gap-max-ms", "100")
        self.assertEqual(rc, 0, out)

    def test_a_flight_that_recorded_nothing_fails(self):
        rc, out = check(fake_run(empty=True), *LOOP, "--gap-max-ms", "100", "--max-error-max", "0.5")
        self.assertEqual(rc, 1, out)
        self.assertIn("FAIL samples: odometry rows", out)

    def test_no_commands_fails_every_command_check_on_its_count(self):
        d = fake_run(gaps=[(0.0, 99.0)])
        rc, out = check(d, *LOOP, "--gap-max-ms", "100")
        self.assertEqual(rc, 1, out)
        for what in ("samples: RTT", "samples: commands seen", "samples: loop-timing rows"):
            self.assertIn(f"FAIL {what}", out)

    def test_nan_statistic_is_a_fail_naming_the_empty_set(self):
        d = fake_run()
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        s["tracking"]["rms_error_after_ramp_m"] = None
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump(s, f)
        rc, out = check(d, "--rms-max", "0.1")
        self.assertEqual(rc, 1, out)
        self.assertIn("empty set: tracking after the ramp-in", out)

    def test_short_flight_has_too_few_rtt_samples(self):
        rc, out = check(fake_run(duration_s=8.0), "--rtt-p99-max", "20")
        self.assertEqual(rc, 1, out)
        self.assertIn("FAIL samples: RTT", out)

    def test_diagnostics_need_their_commands(self):
        d = fake_run(duration_s=5.0)
        write_csv(os.path.join(d, "command.csv"), ["t_s"], [[i] for i in range(400)])
        write_csv(os.path.join(d, "mpc_diagnostics.csv"), ["t_s", "status"], [[i, 0] for i in range(40)])
        rc, out = check(d, "--diagnostics-every", "10")
        self.assertEqual(rc, 1, out)
        self.assertIn("FAIL samples: commands recorded", out)


class StallRule(unittest.TestCase):
    """A 120 ms command gap at 15.0..15.12 s of the flight (20.0 s on the monitor's clock)."""

    def setUp(self):
        self.run = fake_run(gaps=[(15.0, 15.12)])

    def test_gap_over_a_measured_stall_is_a_stall(self):
        m = monitor_file([(1, 20.03, 60.0)])
        rc, out = check(self.run, "--gap-max-ms", "100", monitor=m)
        self.assertEqual(rc, 3, out)
        self.assertIn("STALL longest gap", out)
        with open(os.path.join(self.run, "stall-report")) as f:
            report = [json.loads(x) for x in f]
        self.assertIn("60.0 ms", report[0]["stall"])

    def test_gap_with_the_stall_elsewhere_is_a_fail(self):
        rc, out = check(self.run, "--gap-max-ms", "100", monitor=monitor_file([(1, 25.0, 60.0)]))
        self.assertEqual(rc, 1, out)

    def test_gap_with_a_stall_too_short_to_explain_it_is_a_fail(self):
        # 130 ms gap over a 100 ms bound needs 30 ms explained; a 15 ms stall does not.
        rc, out = check(self.run, "--gap-max-ms", "100", monitor=monitor_file([(1, 20.03, 15.0)]))
        self.assertEqual(rc, 1, out)
        self.assertIn("needs", out)

    def test_gap_without_a_monitor_is_a_fail(self):
        rc, out = check(self.run, "--gap-max-ms", "100")
        self.assertEqual(rc, 1, out)

    def test_rms_failure_beside_a_stall_is_a_fail(self):
        d = fake_run(gaps=[(15.0, 15.12)], rms=0.3)
        rc, out = check(d, "--gap-max-ms", "100", "--rms-max", "0.1", monitor=monitor_file([(1, 20.03, 60.0)]))
        self.assertEqual(rc, 1, out)
        self.assertIn("STALL longest gap", out)

    def test_excursion_to_coast_over_a_stall(self):
        d = fake_run(gaps=[(15.0, 15.12)], states=[(0.0, "WAIT"), (1.0, "NOMINAL"), (15.06, "COAST"), (15.2, "NOMINAL")])
        rc, out = check(d, "--states-exclude", "COAST", monitor=monitor_file([(0, 20.02, 90.0)]))
        self.assertEqual(rc, 3, out)
        rc, out = check(d, "--states-exclude", "COAST", monitor=monitor_file([(0, 22.0, 90.0)]))
        self.assertEqual(rc, 1, out)

    def test_rtt_p99_is_rejudged_on_the_cycles_no_stall_explains(self):
        d = fake_run(rtt_ms=25.0)  # every cycle over the bound: no single stall explains that
        rc, out = check(d, "--rtt-p99-max", "20", monitor=monitor_file([(0, 20.0, 60.0)]))
        self.assertEqual(rc, 1, out)
        self.assertIn("cycles no stall explains", out)


class Failsafe(unittest.TestCase):
    CFG = {"failsafe": {"fresh_timeout_s": 0.05, "coast_max_s": 0.5, "fallback_timeout_s": 3.0},
           "status_rate_hz": 100, "rate_hz": 100}

    def flight(self, coast, fallback, land, order=("COAST", "FALLBACK", "LAND")):
        t_f = 12.0
        times = [t_f + coast, t_f + coast + fallback, t_f + coast + fallback + land]
        states = [(0.0, "WAIT"), (1.0, "NOMINAL")] + list(zip(times, order))
        d = fake_run(duration_s=20.0, gaps=[(t_f, 99.0)], states=states)
        return RunFolder(d), FLIGHT_T0 + int(t_f * S)

    def judge(self, run, fault_ns, monitor=None):
        v = stalls.Verdict(monitor, echo=False)
        check_run.check_failsafe(v, run, fault_ns, self.CFG)
        return v

    def test_on_time_in_order_passes(self):
        # Status rows here are 20 Hz: the transitions land on the 50 ms grid.
        run, f = self.flight(0.05, 0.5, 3.0)
        self.CFG["status_rate_hz"] = 20
        v = self.judge(run, f)
        self.CFG["status_rate_hz"] = 100
        self.assertEqual(v.code(), 0, [c.line() for c in v.checks])

    def test_wrong_order_fails(self):
        run, f = self.flight(0.05, 0.5, 3.0, order=("COAST", "LAND", "FALLBACK"))
        v = self.judge(run, f)
        self.assertEqual(v.code(), 1)
        self.assertIn("in order", v.failed()[0].name)

    def test_late_fallback_fails_without_a_stall_and_stalls_with_one(self):
        run, f = self.flight(0.05, 0.8, 3.0)  # FALLBACK 300 ms late
        v = self.judge(run, f)
        self.assertEqual(v.code(), 1)
        late = [c for c in v.failed() if c.name.startswith("FALLBACK")]
        self.assertTrue(late and late[0].timing)
        m = stalls.Monitor(monitor_file([(0, 17.3, 400.0)]))  # inside COAST (17.05 .. 17.85 on the monitor clock)
        self.assertEqual(self.judge(run, f, m).code(), 3)

    def test_early_coast_is_never_a_stall(self):
        run, f = self.flight(0.0, 0.55, 3.0)  # COAST at the fault itself: 50 ms early
        m = stalls.Monitor(monitor_file([(0, 17.0, 300.0)]))
        v = self.judge(run, f, m)
        self.assertEqual(v.code(), 1)
        self.assertFalse([c for c in v.failed() if c.name.startswith("COAST")][0].timing)

    def test_fault_stamp_is_read_from_its_log(self):
        fd, path = tempfile.mkstemp(dir=TMP)
        os.write(fd, b"12:00:00.000 info [mpc] TEST falling silent after command 1400 (fault_wall_ns=1700000012000000000)\n")
        os.close(fd)
        self.assertEqual(check_run.fault_stamp(path), 1700000012000000000)
        self.assertIsNone(check_run.fault_stamp(path + ".missing"))


class Fleet(unittest.TestCase):
    """check_fleet.py: every vehicle's verdict, then N distinct altitudes; the worst code wins."""

    def fleet(self, alts, gap_uav=None):
        parent = tempfile.mkdtemp(prefix="fake-fleet-", dir=TMP)
        for k, alt in enumerate(alts, 1):
            d = fake_run(gaps=[(15.0, 15.3)] if k == gap_uav else ())
            with open(os.path.join(d, "summary.json")) as f:
                s = json.load(f)
            s["layout"] = {"altitude_m": alt}
            with open(os.path.join(d, "summary.json"), "w") as f:
                json.dump(s, f)
            os.rename(d, os.path.join(parent, f"uav{k}"))
        return parent

    def run_fleet(self, parent, monitor=None):
        env = dict(os.environ, EDGEFLY_STALL_REPORT=os.path.join(parent, "stall-report"))
        env.pop("EDGEFLY_STALL_LOG", None)
        if monitor:
            env["EDGEFLY_STALL_LOG"] = monitor
        p = subprocess.run([sys.executable, os.path.join(HERE, "..", "check_fleet.py"), parent, "--vehicles", "4",
                            "--gap-max-ms", "200", "--min-commands", "1000"], capture_output=True, text=True, env=env)
        return p.returncode, p.stdout + p.stderr

    def test_four_distinct_vehicles_pass(self):
        rc, out = self.run_fleet(self.fleet([2.0, 2.25, 2.5, 2.75]))
        self.assertEqual(rc, 0, out)

    def test_two_equal_altitudes_fail(self):
        rc, out = self.run_fleet(self.fleet([2.0, 2.0, 2.5, 2.75]))
        self.assertEqual(rc, 1, out)

    def test_one_vehicle_stalled_is_a_stall_and_without_the_stall_a_fail(self):
        parent = self.fleet([2.0, 2.25, 2.5, 2.75], gap_uav=3)
        rc, out = self.run_fleet(parent, monitor=monitor_file([(0, 20.05, 250.0)]))
        self.assertEqual(rc, 3, out)
        rc, out = self.run_fleet(parent)
        self.assertEqual(rc, 1, out)


class FleetSimFolder(unittest.TestCase):
    """edgefly-fleet-sim writes summary.json and tracking.csv only: counts from the summary, and a timing
    failure there has no window, so it is a FAIL even beside a stall."""

    def folder(self, gap_ms, after_ramp=1700):
        d = tempfile.mkdtemp(prefix="fake-fleetsim-", dir=TMP)
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump({"source": "edgefly-fleet-sim",
                       "tracking": {"samples_after_ramp": after_ramp, "rms_error_after_ramp_m": 0.01},
                       "timing": {"commands_seen": 2272, "complete_chain_fraction": 1.0, "rtt_ms": {"count": 2272, "p99": 1.9}},
                       "relay": {"accepted": 2374, "final_state": "NOMINAL", "state_sequence": ["WAIT", "NOMINAL"],
                                 "max_command_gap_ms": gap_ms}}, f)
        return d

    def test_counts_and_bounds_from_the_summary(self):
        rc, out = check(self.folder(21.8), "--rms-max", "0.1", "--gap-max-ms", "200", "--min-commands", "1000")
        self.assertEqual(rc, 0, out)
        rc, out = check(self.folder(21.8, after_ramp=0), "--rms-max", "0.1")
        self.assertEqual(rc, 1, out)

    def test_a_gap_without_a_window_is_a_fail_beside_a_stall(self):
        rc, out = check(self.folder(250.0), "--gap-max-ms", "200", monitor=monitor_file([(0, 20.0, 300.0)]))
        self.assertEqual(rc, 1, out)
        self.assertIn("without a window", out)


class ClockOffset(unittest.TestCase):
    """Issue 16's verdicts: the relay's estimated offset against the applied one, the RTT median
    against a reference run, NOMINAL after the first NOMINAL."""
    OFF_S, PPM = -3600.0, 200.0

    def shifted_run(self, error_ms=0.0, exact=0, rtt_ms=0.6):
        d = fake_run(rtt_ms=rtt_ms)
        run = RunFolder(d)
        anchor = FLIGHT_T0 - 10 * S
        rows = []
        for i, (t, r) in enumerate(run.timing):
            off = check_run.applied_offset_ms(run.wall_ns(t), self.OFF_S, self.PPM, anchor) + (error_ms if i == 500 else 0)
            rows.append([t, "mpc", i, 0.2, 0.2, 0.2, rtt_ms, 0.1, off, exact])
        write_csv(os.path.join(d, "loop_timing.csv"), ["t_s", "controller", "seq", "t_ttre_ms", "t_exec_ms", "t_tter_ms",
                                                       "rtt_ms", "solve_ms", "clock_offset_ms", "offset_exact"], rows)
        return d, f"{self.OFF_S},{self.PPM},{anchor}"

    def test_applied_offset_inverts_the_shim_exactly(self):
        anchor = 1_700_000_000_000_000_000
        real = anchor + 20 * S
        robot = real + int(self.OFF_S * 1e9) + int(self.PPM * 1e-6 * (real - anchor))
        self.assertAlmostEqual(check_run.applied_offset_ms(robot, self.OFF_S, self.PPM, anchor), (real - robot) * 1e-6,
                               places=3)
        # The drift's share: 20 s at 200 ppm = 4 ms beyond the hour (not 0.72 s, as robot - anchor would give).
        self.assertAlmostEqual(check_run.applied_offset_ms(robot, self.OFF_S, self.PPM, anchor), 3600e3 - 4.0, places=3)

    def test_estimates_within_a_millisecond_pass_and_one_off_fails(self):
        d, spec = self.shifted_run()
        rc, out = check(d, "--clock-offset=" + spec, "--offset-error-max-ms", "1")
        self.assertEqual(rc, 0, out)
        d, spec = self.shifted_run(error_ms=1.5)
        rc, out = check(d, "--clock-offset=" + spec, "--offset-error-max-ms", "1")
        self.assertEqual(rc, 1, out)
        d, spec = self.shifted_run(exact=1)  # split as one host: the relay did not see another host
        rc, out = check(d, "--clock-offset=" + spec)
        self.assertEqual(rc, 1, out)
        self.assertIn("offset_exact", out)

    def test_rtt_median_against_the_reference(self):
        ref = fake_run(rtt_ms=0.6)
        rc, out = check(fake_run(rtt_ms=0.9), "--rtt-median-ref", ref, "--rtt-median-delta-max", "0.5")
        self.assertEqual(rc, 0, out)
        rc, out = check(fake_run(rtt_ms=1.2), "--rtt-median-ref", ref, "--rtt-median-delta-max", "0.5")
        self.assertEqual(rc, 1, out)

    def test_nominal_after_start(self):
        rc, out = check(fake_run(), "--nominal-after-start")
        self.assertEqual(rc, 0, out)
        rc, out = check(fake_run(states=[(0.0, "WAIT"), (1.0, "NOMINAL"), (10.0, "COAST"), (10.2, "NOMINAL")]),
                        "--nominal-after-start")
        self.assertEqual(rc, 1, out)
        rc, out = check(fake_run(states=[(0.0, "WAIT")]), "--nominal-after-start", "--min-commands", "0")
        self.assertEqual(rc, 1, out)


class Percentile(unittest.TestCase):
    def test_percentile_of_nothing_is_nan(self):
        self.assertTrue(math.isnan(check_run.percentile([], 0.99)))
        self.assertEqual(check_run.percentile([1.0, 2.0, 3.0], 0.5), 2.0)


if __name__ == "__main__":
    unittest.main()
