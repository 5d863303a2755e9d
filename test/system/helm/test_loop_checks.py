#!/usr/bin/env python3
"""system.helm.test_loop: the helm test's judge (helm/edgefly/files/test-loop.sh --judge) on
fabricated run folders. A clean 15 s flight (relay status 20 Hz, commands and odometry 100 Hz,
RMS error 0.01 m, MPC and relay scrapes 5.5 s apart) must PASS; each defect, placed inside the
judged window (the last 5 s), must fail exactly the one check that guards it, with its message;
the same defect before the window must pass (the window is what is judged). Exits 1 if any case
went wrong. Needs bash and awk, as the image does."""
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
from wire_names import relay_state_names  # noqa: E402  (the IDL constants, as the relay's build reads them)

# What the relay serves as the HELP text of edgefly_relay_state (kRelayStateLegend, generated from
# the same IDL lines): the judge takes the state's number from it.
RELAY_STATE_HELP = "# HELP edgefly_relay_state %s\n# TYPE edgefly_relay_state gauge\n" % " ".join(
    "%d %s" % (i, n) for i, n in enumerate(relay_state_names()))
SCRIPT = os.path.normpath(os.path.join(HERE, "..", "..", "..", "helm", "edgefly", "files", "test-loop.sh"))
D, W = 15, 5
ENV = {"EDGEFLY_TEST_VEHICLE": "uav1", "EDGEFLY_TEST_DURATION_S": str(D), "EDGEFLY_TEST_WINDOW_S": str(W),
       "EDGEFLY_TEST_STATE": "NOMINAL", "EDGEFLY_TEST_MAX_RMS_M": "0.1", "EDGEFLY_TEST_MAX_GAP_MS": "100",
       "EDGEFLY_TEST_MIN_STATUS_HZ": "10", "EDGEFLY_TEST_MIN_COMMAND_HZ": "50", "EDGEFLY_TEST_MIN_TRACKING_HZ": "50",
       "EDGEFLY_TEST_MIN_SOLVE_HZ": "50", "EDGEFLY_TEST_MPC": "mpc-a=mpc-a.invalid:9103",
       "EDGEFLY_TEST_RELAY": "relay.invalid:9104"}


def flight(state=lambda t: "NOMINAL", status_hz=20.0, status_end=None, cmd=lambda t: True, err=lambda t: 0.01,
           track=True, solves=(500, 1050), safe=(0, 0), mpc_health=("200 solving", "200 solving"),
           relay_state=(1, 1), relay_health=("200 NOMINAL", "200 NOMINAL"), dur=D, scrapes=True, relay_help=True):
    """The files of one run folder (name -> text), shaped as edgefly-recorder and scrape() write them."""
    f = {}
    status_end = dur - 0.02 if status_end is None else status_end
    rows, acc, t, k = ["t_s,state,active_controller,accepted,rejected_stale,rejected_order,rejected_nonfinite,"
                       "rejected_range,rejected_coverage,controller_switches,last_command_rtt_ms"], 0, 0.5, 0
    while t <= status_end + 1e-9:
        acc = int((t - 0.5) * 100)
        rows.append("%.3f,%s,mpc-a,%d,0,0,0,0,0,0,3.1" % (t, state(t), acc))
        k += 1
        t = 0.5 + k / status_hz
    f["relay_status.csv"] = "\n".join(rows) + "\n"
    rows = ["t_s,controller,seq,t_ttre_ms,t_exec_ms,t_tter_ms,rtt_ms,solve_ms,clock_offset_ms,offset_exact"]
    for i in range(60, int(dur * 100)):
        t = i / 100.0
        if cmd(t):
            rows.append("%.3f,mpc-a,%d,0.2,0.1,0.2,0.6,0.1,0,1" % (t, i))
    f["loop_timing.csv"] = "\n".join(rows) + "\n"
    rows = ["t_s,x_m,y_m,z_m,x_ref_m,y_ref_m,z_ref_m,error_m"]
    if track:
        for i in range(100, int(dur * 100)):
            t = i / 100.0
            rows.append("%.3f,0,0,1,0,0,1,%.4f" % (t, err(t)))
    f["tracking.csv"] = "\n".join(rows) + "\n"
    f["summary.json"] = "{}\n"
    if not scrapes:
        return f
    t1, t2 = 1000.0, 1005.5
    f["scrapes/times"] = "1 mpc-a %.3f\n1 relay %.3f\n2 mpc-a %.3f\n2 relay %.3f\n" % (t1, t1, t2, t2)
    for n in (1, 2):
        f["scrapes/%d-mpc-a.healthz" % n] = mpc_health[n - 1] + "\n"
        f["scrapes/%d-mpc-a.metrics" % n] = (
            '# TYPE edgefly_mpc_solves_total counter\nedgefly_mpc_solves_total{vehicle="uav1",component="mpc"} %d\n'
            'edgefly_mpc_safe_plans_total{vehicle="uav1",component="mpc"} %d\n'
            'edgefly_mpc_solve_time_us_bucket{vehicle="uav1",component="mpc",le="50"} 3\n' % (solves[n - 1], safe[n - 1]))
        f["scrapes/%d-mpc-a.metrics.code" % n] = "200\n"
        f["scrapes/%d-relay.healthz" % n] = relay_health[n - 1] + "\n"
        f["scrapes/%d-relay.metrics" % n] = (RELAY_STATE_HELP if relay_help else "") + (
            'edgefly_relay_state{vehicle="uav1",component="command_relay"} %d\n'
            'edgefly_relay_commands_accepted_total{vehicle="uav1",component="command_relay"} %d\n'
            'edgefly_relay_rtt_ms_count{vehicle="uav1",component="command_relay"} 7\n' % (relay_state[n - 1], 400 + (n - 1) * 550))
        f["scrapes/%d-relay.metrics.code" % n] = "200\n"
    return f


# name, run folder, expected: None = PASS, else a message fragment of the one failing check
CASES = [
    ("clean flight", flight(), None),
    ("COAST for one status sample inside the window", flight(state=lambda t: "COAST" if abs(t - 12.0) < 0.01 else "NOMINAL"),
     "relay not NOMINAL throughout the window: 1 of"),
    ("COAST and FALLBACK before the window", flight(state=lambda t: "FALLBACK" if 4 < t < 6 else "NOMINAL"), None),
    ("relay status at 5 Hz (too few samples)", flight(status_hz=5.0), "relay state not judged: 26 relay/status samples"),
    ("relay status stops 3 s before the end", flight(status_end=12.0), "last relay/status sample at 12.000 s"),
    ("250 ms without commands inside the window", flight(cmd=lambda t: not (12.0 <= t < 12.25)), "largest command gap 260.0 ms"),
    ("the same gap before the window", flight(cmd=lambda t: not (5.0 <= t < 5.25)), None),
    ("commands stop 0.3 s before the end", flight(cmd=lambda t: t < D - 0.3), "largest command gap 260.0 ms"),
    ("no command at all", flight(cmd=lambda t: False), "command gap not judged: 0 commands"),
    ("RMS error 0.3 m inside the window", flight(err=lambda t: 0.3 if t >= D - W - 1 else 0.01), "RMS tracking error 0.3000 m"),
    ("large error before the window only", flight(err=lambda t: 2.0 if t < 9 else 0.01), None),
    ("no tracking sample (empty is not zero)", flight(track=False), "tracking error not judged: 0 tracking samples"),
    ("MPC solves stop rising", flight(solves=(500, 520)), "mpc-a solves: 500 -> 520"),
    ("MPC /healthz 503 at the second scrape", flight(mpc_health=("200 solving", "503 odometry arrives but no solve")),
     "mpc-a /healthz: '200 solving' then '503"),
    ("MPC publishes a safe plan", flight(safe=(0, 1)), "published 1 hover safe plans"),
    ("relay gauge in COAST at a scrape", flight(relay_state=(1, 2)), "relay edgefly_relay_state 1 then 2"),
    ("relay /metrics without the state legend", flight(relay_help=False),
     "relay edgefly_relay_state not judged: no state NOMINAL in the relay's legend"),
    ("relay /healthz answers FALLBACK", flight(relay_health=("200 NOMINAL", "200 FALLBACK")), "relay /healthz: '200 NOMINAL' then '200 FALLBACK'"),
]


def judge(files, tmp):
    d = tempfile.mkdtemp(dir=tmp)
    for name, text in files.items():
        os.makedirs(os.path.dirname(os.path.join(d, name)), exist_ok=True)
        with open(os.path.join(d, name), "w") as fh:
            fh.write(text)
    env = dict(os.environ, **ENV)
    r = subprocess.run(["bash", SCRIPT, "--judge", d], capture_output=True, text=True, env=env, timeout=60)
    return r.returncode, r.stdout + r.stderr


class Endpoint:
    """A component's HTTP endpoint on 127.0.0.1 (a free port): /healthz answers `health`, /metrics
    a counter that rises at `hz` from its start, as the MPC's solves or the relay's accepted commands."""

    def __init__(self, health, counter, hz, extra=""):
        import http.server
        import threading
        import time
        start = time.monotonic()

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self):
                if self.path == "/healthz":
                    body = health + "\n"
                elif self.path == "/metrics":
                    body = '%s{vehicle="uav1"} %d\n%s' % (counter, int((time.monotonic() - start) * hz), extra)
                else:
                    self.send_error(404)
                    return
                self.send_response(200)
                self.send_header("Content-Type", "text/plain")
                self.end_headers()
                self.wfile.write(body.encode())

            def log_message(self, *args):
                pass

        self.server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.port = self.server.server_address[1]
        threading.Thread(target=self.server.serve_forever, daemon=True).start()

    def close(self):
        self.server.shutdown()


def live_case(tmp):
    """Live mode end to end without DDS: a stand-in recorder command that leaves a clean run
    folder after its duration, and real HTTP endpoints scraped over bash's /dev/tcp."""
    dur, win = 4, 2
    prepared = tempfile.mkdtemp(dir=tmp)
    for name, text in flight(dur=dur, scrapes=False).items():
        with open(os.path.join(prepared, name), "w") as fh:
            fh.write(text)
    out = os.path.join(tmp, "live-run")
    mpc = Endpoint("solving", "edgefly_mpc_solves_total", 100, 'edgefly_mpc_safe_plans_total{vehicle="uav1"} 0\n')
    relay = Endpoint("NOMINAL", "edgefly_relay_commands_accepted_total", 100, 'edgefly_relay_state{vehicle="uav1"} 1\n' + RELAY_STATE_HELP)
    try:
        env = dict(os.environ, **ENV)
        env.update({"EDGEFLY_TEST_DURATION_S": str(dur), "EDGEFLY_TEST_WINDOW_S": str(win), "EDGEFLY_TEST_OUT": out,
                    "EDGEFLY_TEST_MPC": "mpc-a=127.0.0.1:%d" % mpc.port, "EDGEFLY_TEST_RELAY": "127.0.0.1:%d" % relay.port})
        recorder = ["bash", "-c", 'sleep "$1" && mkdir -p "$2" && cp "$3"/* "$2"/', "_", str(dur), out, prepared]
        r = subprocess.run(["bash", SCRIPT] + recorder, capture_output=True, text=True, env=env, timeout=60)
    finally:
        mpc.close()
        relay.close()
    out_text = r.stdout + r.stderr
    rising = [ln for ln in out_text.splitlines() if "rising" in ln and ln.startswith("test-loop: ok")]
    good = r.returncode == 0 and "test-loop: PASS" in out_text and len(rising) == 2
    print("%s live mode (stand-in recorder, real HTTP scrapes): %s" % ("ok  " if good else "FAIL",
          "; ".join(ln[len("test-loop: ok   "):] for ln in rising) if good else "exit %d" % r.returncode))
    if not good:
        print("\n".join("       " + ln for ln in out_text.splitlines()))
    return good


def main():
    tmp = tempfile.mkdtemp(prefix="edgefly-test-loop.")
    wrong = 0
    try:
        for name, files, expect in CASES:
            rc, out = judge(files, tmp)
            fails = [ln for ln in out.splitlines() if ln.startswith("test-loop: FAIL")]
            if expect is None:
                good = rc == 0 and not fails and "test-loop: PASS" in out
                detail = "PASS (%d ok lines)" % sum(1 for ln in out.splitlines() if ln.startswith("test-loop: ok"))
            else:
                good = rc != 0 and len(fails) == 1 and expect in fails[0]
                detail = fails[0][len("test-loop: "):] if fails else "no FAIL line"
            print("%s %s: %s" % ("ok  " if good else "FAIL", name, detail))
            if not good:
                wrong += 1
                print("     expected %s; exit %d; output:\n%s" % ("PASS" if expect is None else "one FAIL with '%s'" % expect, rc,
                                                                  "\n".join("       " + ln for ln in out.splitlines())))
        if not live_case(tmp):
            wrong += 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("test_loop: %d of %d cases as expected" % (len(CASES) + 1 - wrong, len(CASES) + 1))
    return 1 if wrong else 0


if __name__ == "__main__":
    sys.exit(main())
