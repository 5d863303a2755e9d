#!/usr/bin/env python3
"""Resilience suite (docs/resilience.md): flies the circle over real DDS, injects one fault after
another, and checks the numbers each fault must meet. Every flight is bounded (the recorder ends it)
and the suite prints one table: fault, command gap, max error, relay states visited, recovered.

  resilience.py [--bin DIR] [--only standby,upgrade,single,outage,lossy] [--out FILE.md]

Flights (faults within one flight are independent and separated in time):
  standby   two MPC replicas, EXCLUSIVE ownership: kill -9 the primary; then kill one of the two
            discovery servers, restart the standby (kill -9, launcher restarts it) and make it take over
  upgrade   zero-downtime upgrade: start mpc-b with a higher strength beside mpc-a, stop mpc-a
  single    one MPC: SIGSTOP 2 s + SIGCONT; kill -9 (the launcher restarts it); garbage at 1 kHz
  outage    link emulator: a 0.5 s outage, and (a second flight) a 3 s outage of both directions
  lossy     link emulator: 20 % loss and 50 ms jitter both ways for 30 s

Only processes this script started are signalled, each by its pid (the launcher prints them).
Every check verifies its sample count first. The checks are judged by test/tools/stalls.py against
the stall monitor that test/tools/timed_test.py runs beside the suite ($EDGEFLY_STALL_LOG): a flight
whose failed checks are all timing checks overlapping a measured host stall (STALL) is flown once
more, and its STALLs are written to $EDGEFLY_TEST_SUMMARY; nothing else is ever flown again. A second
STALL fails ("stalled twice: not judged"). Exit 0 when every case passed, else 1.
"""
import argparse
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "test", "tools"))
import stalls  # noqa: E402  the rule that tells a host stall from a fault
from check_run import check_gaps, check_max_error, check_states, MIN_TRACK_SAMPLES  # noqa: E402
from run_folder import RunFolder, num  # noqa: E402
from wire_names import relay_state_names  # noqa: E402

# The suite's stall monitor ($EDGEFLY_STALL_LOG, set by test/tools/timed_test.py), loaded in main().
MONITOR = None
# Tracking samples a fault's window needs before its max error is judged: 1 s of 100 Hz odometry.
MIN_WINDOW_TRACK = 100
LAUNCH = os.path.join(ROOT, "bringup", "launch")
CFG = os.path.join(ROOT, "bringup", "uav1")
# Metrics ports of the suite's flights: not the bringup defaults 9101-9106, which other tests' flights
# use. The HTTP endpoint sets SO_REUSEPORT, so a second flight on the same port would not fail: the
# kernel would split our scrapes between the two processes.
PORT_BASE = int(os.environ.get("RESILIENCE_PORT_BASE", "9200"))
METRICS = {"vehicle": PORT_BASE + 1, "reference": PORT_BASE + 2, "mpc": PORT_BASE + 3, "relay": PORT_BASE + 4,
           "recorder": PORT_BASE + 5, "link": PORT_BASE + 6, "mpc-b": PORT_BASE + 13}
PORT_VARS = {"VEHICLE_PORT": METRICS["vehicle"], "REFERENCE_PORT": METRICS["reference"], "MPC_PORT": METRICS["mpc"],
             "RELAY_PORT": METRICS["relay"], "RECORDER_PORT": METRICS["recorder"], "LINK_PORT": METRICS["link"],
             "MPC_B_METRICS_PORT": METRICS["mpc-b"]}
STATE_NAMES = relay_state_names()  # the IDL constants, index = value (test/tools/wire_names.py)
# Discovery-server ports of this suite: away from the bringup default 11811 and the other tests' 1191x.
DS_BASE = int(os.environ.get("RESILIENCE_DS_PORT", "11921"))


def log(msg):
    print(f"[resilience {time.strftime('%H:%M:%S')}] {msg}", flush=True)


# ---------------------------------------------------------------------------------------------------
# Processes and metrics
# ---------------------------------------------------------------------------------------------------
def port_busy(port):
    with socket.socket() as s:
        s.settimeout(0.2)
        return s.connect_ex(("127.0.0.1", port)) == 0


def other_flights():
    """Loop processes of someone else's flight (this suite has none running between its flights)."""
    names = ("edgefly-command", "edgefly-mpc", "edgefly-recorde", "edgefly-state-p")
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            comm = open(f"/proc/{pid}/comm").read().strip()
        except OSError:
            continue
        if comm.startswith(names):
            found.append(f"{comm}[{pid}]")
    return found


def wait_quiet(ports, timeout_s):
    """Waits while our metrics ports are taken or another flight runs on this host: two flights on 2
    cores starve each other's 100 Hz loops, and that is not the fault under test. After timeout_s it
    flies anyway (a taken port is still an error)."""
    end = time.time() + timeout_s
    while True:
        busy = [p for p in ports if port_busy(p)]
        others = other_flights()
        if not busy and not others:
            return
        if time.time() > end:
            if busy:
                raise RuntimeError(f"ports {busy} still in use after {timeout_s:.0f} s (another flight running?)")
            log(f"another flight is still running ({', '.join(others[:4])}): flying anyway, expect a loaded host")
            return
        log(f"waiting: {'ports ' + str(busy) + ' in use; ' if busy else ''}other flight processes {', '.join(others[:4])}")
        time.sleep(5)


def scrape(port, timeout=1.0):
    """Prometheus text -> {(name, labels-without-const): value}."""
    out = {}
    try:
        text = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=timeout).read().decode()
    except OSError:
        return None
    for line in text.splitlines():
        m = re.match(r'^([a-zA-Z_:][\w:]*)(?:\{(.*)\})?\s+(\S+)$', line)
        if not m:
            continue
        labels = dict(re.findall(r'(\w+)="([^"]*)"', m.group(2) or ""))
        for k in ("vehicle", "component", "namespace", "role"):
            labels.pop(k, None)
        out[(m.group(1), tuple(sorted(labels.items())))] = float(m.group(3))
    return out


def metric(scraped, name, **labels):
    if not scraped:
        return float("nan")
    want = tuple(sorted(labels.items()))
    total, found = 0.0, False
    for (n, l), v in scraped.items():
        if n == name and all(item in l for item in want):
            total += v
            found = True
    return total if found else float("nan")


class Flight:
    """One edgefly-launch run, plus processes the suite starts beside it."""

    def __init__(self, suite, name, launch_file, variables, duration_s):
        self.suite, self.name, self.duration_s = suite, name, duration_s
        suite.flights += 1
        self.run_name = f"res-{name}-{os.getpid()}-{suite.flights}"
        self.run_dir = os.path.join(ROOT, "runs", self.run_name)
        self.launch_file = os.path.join(LAUNCH, launch_file)
        self.variables = dict({k: str(v) for k, v in PORT_VARS.items()}, **variables, DURATION=str(duration_s),
                              RUN_NAME=self.run_name)
        self.pids, self.restarts, self.ready, self.lines = {}, {}, set(), []
        self.events = []  # (label, wall ns)
        self.extra = {}  # processes started by the suite: name -> Popen
        self.data = {}   # measurements taken during the flight (metric scrapes) for the checks
        self.lock = threading.Lock()
        self.launcher = None
        self.rc = None

    # -- launcher
    def start(self):
        env = dict(os.environ, PATH=self.suite.bin + os.pathsep + os.environ["PATH"])
        cmd = ["edgefly-launch", self.launch_file, "--color", "never"]
        for k, v in self.variables.items():
            cmd += ["--var", f"{k}={v}"]
        log(f"{self.name}: {' '.join(cmd[:2])} ({self.duration_s} s) -> runs/{self.run_name}")
        self.launcher = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                         text=True, bufsize=1, preexec_fn=self.suite.renice)
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self):
        for line in self.launcher.stdout:
            line = line.rstrip("\n")
            with self.lock:
                self.lines.append((time.time_ns(), line))
                m = re.search(r"\| started (\S+) \(pid (\d+)\)(, restart (\d+))?", line)
                if m:
                    self.pids[m.group(1)] = int(m.group(2))
                    if m.group(4):
                        self.restarts[m.group(1)] = int(m.group(4))
                m = re.search(r"\| (\S+) is ready", line)
                if m:
                    self.ready.add(m.group(1))
            if self.suite.verbose or re.search(r"launch\s+\||FAILED|restart", line):
                print(f"    {line}", flush=True)

    def pid(self, proc):
        with self.lock:
            return self.pids[proc]

    def line_after(self, pattern, after_ns=0):
        with self.lock:
            for t, line in self.lines:
                if t >= after_ns and re.search(pattern, line):
                    return t
        return None

    def match_gained(self, proc, after_ns):
        """True once `proc` logged a command-writer match count rising ("matched: 3 (was 2)") after after_ns."""
        with self.lock:
            for t, line in self.lines:
                m = re.search(rf"^{re.escape(proc)}\s*\|.*command writers matched: (\d+) \(was (\d+)\)", line)
                if t >= after_ns and m and int(m.group(1)) > int(m.group(2)):
                    return True
        return False

    def wait_for(self, what, predicate, timeout_s):
        end = time.time() + timeout_s
        while time.time() < end:
            if self.launcher.poll() is not None:
                raise RuntimeError(f"{self.name}: the launcher exited ({self.launcher.returncode}) while waiting for {what}")
            v = predicate()
            if v:
                return v
            time.sleep(0.05)
        raise RuntimeError(f"{self.name}: timed out after {timeout_s} s waiting for {what}")

    def relay_state(self):
        s = scrape(METRICS["relay"], timeout=0.5)
        v = metric(s, "edgefly_relay_state")
        return None if math.isnan(v) else STATE_NAMES[int(v)]

    def wait_nominal(self, timeout_s=40):
        self.wait_for("relay NOMINAL", lambda: self.relay_state() == "NOMINAL", timeout_s)
        return time.time()

    def event(self, label):
        self.events.append((label, time.time_ns()))
        log(f"{self.name}: {label}")

    def signal(self, proc, sig, label=None, group=True):
        """Signals a process the launcher started for us, by its pid (its process group for
        `fastdds discovery`, whose server is a child of a Python wrapper)."""
        if proc in self.extra:
            pid = self.extra[proc].pid
            group = False
        else:
            pid = self.pid(proc)
        self.event(label or f"{signal.Signals(sig).name} {proc}")
        if group:
            os.killpg(pid, sig)
        else:
            os.kill(pid, sig)

    def spawn(self, name, cmd):
        """A process beside the launcher's (driven by the suite: upgrade replicas, the rogue)."""
        env = dict(os.environ, PATH=self.suite.bin + os.pathsep + os.environ["PATH"],
                   ROS_DISCOVERY_SERVER=self.variables.get("DISCOVERY", ""))
        os.makedirs(os.path.join(self.run_dir, "logs"), exist_ok=True)
        out = open(os.path.join(self.run_dir, "logs", f"{name}.log"), "w")
        self.extra[name] = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
                                            preexec_fn=self.suite.renice)
        self.event(f"start {name}")
        return self.extra[name]

    def sleep_until(self, t_wall):
        while time.time() < t_wall:
            if self.launcher.poll() is not None:
                raise RuntimeError(f"{self.name}: the launcher exited ({self.launcher.returncode}) early")
            time.sleep(min(0.02, max(0.0, t_wall - time.time())))

    def finish(self, timeout_s=60):
        try:
            self.rc = self.launcher.wait(timeout=self.duration_s + timeout_s)
        except subprocess.TimeoutExpired:
            self.launcher.send_signal(signal.SIGTERM)
            self.rc = self.launcher.wait(timeout=30)
        for name, p in self.extra.items():
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        log(f"{self.name}: launcher exit {self.rc}")
        self.save()
        return Run(self)

    def save(self):
        """What the analysis needs besides the run folder, so a flight can be re-checked (--recheck)."""
        os.makedirs(self.run_dir, exist_ok=True)
        with open(os.path.join(self.run_dir, "resilience-flight.json"), "w") as fh:
            json.dump({"name": self.name, "events": self.events, "restarts": self.restarts, "rc": self.rc,
                       "extra_rc": {k: p.returncode for k, p in self.extra.items()}, "data": self.data}, fh, indent=1,
                      default=str)

    @staticmethod
    def load(suite, run_dir):
        j = json.load(open(os.path.join(run_dir, "resilience-flight.json")))
        f = Flight(suite, j["name"], "-", {}, 0)
        f.run_dir, f.events, f.restarts, f.rc, f.data = run_dir, [tuple(e) for e in j["events"]], j["restarts"], j["rc"], j["data"]
        f.extra = {k: type("Done", (), {"returncode": v, "pid": -1})() for k, v in j["extra_rc"].items()}
        return f


# ---------------------------------------------------------------------------------------------------
# Run folder analysis
# ---------------------------------------------------------------------------------------------------
class Run(RunFolder):
    """A finished flight's run folder (test/tools/run_folder.py) plus the suite's events on its clock."""

    def __init__(self, flight):
        # Rows far off the reference are a rogue's implausible odometry that the recorder also logged
        # (it trusts the wire); the vehicle cannot be 100 m off within a 20 s flight.
        super().__init__(flight.run_dir, max_plausible_error_m=100.0)
        self.flight = flight
        if self.t0_ns is None:
            raise RuntimeError(f"no odometry recorded in {self.dir} (see its logs/)")

    def t(self, label):
        """Recorder time [s] of the suite's event `label` (first match)."""
        for l, ns in self.flight.events:
            if l == label:
                return self.rel_s(ns)
        raise KeyError(label)

    def t_wall(self, ns):
        return self.rel_s(ns)


# ---------------------------------------------------------------------------------------------------
# Checks and the table
# ---------------------------------------------------------------------------------------------------
class Case:
    """One fault's checks, judged by test/tools/stalls.py's rule against the suite's stall monitor:
    a timing check (command gap, relay states, error after the fault, recovery time) that fails with
    a measured host stall in its window is a STALL; any other failure is a FAIL."""

    def __init__(self, fault, flight_name):
        self.fault, self.flight, self.row = fault, flight_name, {}
        self.v = stalls.Verdict(MONITOR, label=fault, echo=False)

    def check(self, what, value, ok, bound, timing=False, window=None, need_ms=0.0):
        """window: (t_from, t_to) in recorder seconds of the run the case judges (self.run)."""
        w = (self.run.wall_ns(window[0]), self.run.wall_ns(window[1])) if window else None
        return self.v.check(what, value, ok, bound, timing=timing, window=w, need_ms=need_ms)

    @property
    def checks(self):
        return self.v.checks

    @property
    def ok(self):
        return bool(self.v.checks) and not self.v.failed()

    @property
    def stalled(self):
        """Failed, and every failure a STALL."""
        return bool(self.v.failed()) and self.v.code() == 3

    @property
    def result(self):
        return "pass" if self.ok else ("STALL" if self.stalled else "FAIL")


def case(fault, flight_name, run):
    c = Case(fault, flight_name)
    c.run = run
    return c


def fmt(v, nd=3):
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        if math.isinf(v):
            return "inf"
        return f"{v:.{nd}f}"
    return str(v)


def states_text(seq):
    """A state sequence for the table; long flickering ones (lossy link) as the states and a count."""
    if len(seq) <= 7:
        return " > ".join(seq)
    order = []
    for st in seq:
        if st not in order:
            order.append(st)
    return f"{', '.join(order)} ({len(seq) - 1} changes)"


def add_row(case, w, recovered, note=""):
    case.row = {"fault": case.fault, "gap_ms": w["gap_ms"], "max_error_m": w["max_error_m"],
                "states": states_text(w["states"]), "recovered": "yes" if recovered else "no", "note": note}


def table(cases):
    head = "| fault | command gap [ms] | max error [m] | relay states visited | recovered | notes | result |"
    lines = [head, "|---|---:|---:|---|---|---|---|"]
    for c in cases:
        r = c.row or {"fault": c.fault, "gap_ms": float("nan"), "max_error_m": float("nan"), "states": "-",
                      "recovered": "-", "note": "did not run"}
        lines.append(f"| {r['fault']} | {fmt(r['gap_ms'], 0)} | {fmt(r['max_error_m'])} | {r['states']} | "
                     f"{r['recovered']} | {r['note']} | {c.result} |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------
# Flights
# ---------------------------------------------------------------------------------------------------
def ds_vars(base):
    return {"DS_PORT": str(base), "DS_PORT_B": str(base + 1), "DISCOVERY": f"127.0.0.1:{base};127.0.0.1:{base + 1}"}


def fly_standby(suite):
    """kill -9 the primary with a standby running; then a discovery server dies and a component restarts."""
    f = Flight(suite, "standby", "standby.launch.yaml",
               dict(ds_vars(DS_BASE), TRAJECTORY="circle", RESTART_DELAY_S="0.2", DS_RESTART_DELAY_S="30"), 30)
    f.start()
    t_nom = f.wait_nominal()
    base = t_nom + 7.0  # ramp-in (5 s + 0.5 s start delay) done
    f.sleep_until(base)
    f.signal("mpc-a", signal.SIGKILL, "kill -9 mpc-a")
    # mpc-a comes back (restart: on-failure) and, stronger, takes ownership back.
    f.wait_for("mpc-a restarted", lambda: f.restarts.get("mpc-a", 0) >= 1, 10)
    f.sleep_until(base + 6.0)
    f.signal("discovery0", signal.SIGKILL, "kill -9 discovery server 0")
    f.sleep_until(base + 7.0)
    f.signal("mpc-b", signal.SIGKILL, "kill -9 mpc-b")
    f.wait_for("mpc-b restarted", lambda: f.restarts.get("mpc-b", 0) >= 1, 10)
    t_kill_b = f.events[-1][1]
    f.wait_for("mpc-b ready again", lambda: f.line_after(r"mpc-b is ready", t_kill_b), 15)
    # Ready (/healthz answers) says neither that the relay has matched mpc-b's command writer nor that
    # mpc-b solves (healthy while it still waits for odometry and reference): each of those matches
    # goes through server 1 alone, and on a loaded host one can come seconds later. Wait (bounded)
    # for both sides of the command match and for its solve counter to move before taking the
    # primary away; the checks report the times.
    t_ready = time.time()
    end = t_ready + 10.0
    matched_b = matched_relay = solving_b = None
    first_solves = None
    while time.time() < end and (matched_b is None or matched_relay is None or solving_b is None):
        text = scrape(METRICS["mpc-b"], timeout=0.5)
        if matched_b is None and metric(text, "edgefly_mpc_command_readers_matched") >= 1:
            matched_b = time.time() - t_ready
        solves = metric(text, "edgefly_mpc_solves_total")
        if solving_b is None and not math.isnan(solves):
            if first_solves is None:
                first_solves = solves
            elif solves > first_solves:
                solving_b = time.time() - t_ready
        if matched_relay is None and f.match_gained("relay", t_kill_b):
            matched_relay = time.time() - t_ready
        time.sleep(0.05)
    f.data["mpc_b_match_after_ready_s"] = {"mpc-b": matched_b, "relay": matched_relay, "solving": solving_b}
    f.sleep_until(max(time.time() + 2.0, base + 11.0))
    before = {"relay": scrape_list(METRICS["relay"]), "mpc-b": scrape_list(METRICS["mpc-b"])}
    f.signal("mpc-a", signal.SIGKILL, "kill -9 mpc-a again")
    # What the relay and mpc-b did in the 2 s after (printed with the check, so a red run says
    # whether mpc-b's commands arrived and were refused, or never came).
    time.sleep(2.0)
    f.data["second_kill"] = {"before": before,
                             "after": {"relay": scrape_list(METRICS["relay"]), "mpc-b": scrape_list(METRICS["mpc-b"])}}
    return f


def second_kill_text(d):
    """'relay accepted +N, rejected {reason: +n}, deadline missed +n, writers matched N; mpc-b solves +N'."""
    if not d or not all(d[k].get(p) for k in ("before", "after") for p in ("relay", "mpc-b")):
        return "metrics not scraped"
    b = {p: unlist(v) for p, v in d["before"].items()}
    a = {p: unlist(v) for p, v in d["after"].items()}

    def delta(proc, name, **labels):
        return metric(a[proc], name, **labels) - metric(b[proc], name, **labels)

    rejected = {}
    for (n, labels), _ in a["relay"].items():
        if n == "edgefly_relay_commands_rejected_total":
            reason = dict(labels).get("reason", "?")
            v = delta("relay", n, reason=reason)
            if v:
                rejected[reason] = int(v)
    return (f"relay accepted +{delta('relay', 'edgefly_relay_commands_accepted_total'):.0f}, rejected {rejected or '{}'}, "
            f"deadline missed +{delta('relay', 'edgefly_relay_command_deadline_missed_total'):.0f}, writers matched "
            f"{metric(a['relay'], 'edgefly_relay_command_writers_matched'):.0f}; mpc-b solves "
            f"+{delta('mpc-b', 'edgefly_mpc_solves_total'):.0f} (2 s after the kill)")


def check_standby(f, run):
    cases = []
    c = case("kill -9 primary MPC, standby running", "standby", run)
    t = run.t("kill -9 mpc-a")
    w = run.window(t, t + 4.0)
    after = run.window(t + 0.3, t + 1.0)
    add_row(c, w, w["final_state"] == "NOMINAL",
            f"controller_switches {w['first'].get('controller_switches', '?')} -> {w['last'].get('controller_switches', '?')}"
            f" (to mpc-b, back to the restarted mpc-a); played {', '.join(w['controllers'])}")
    check_gaps(c.v, run, 100, t, t + 4.0, name="command gap [ms]")
    check_states(c.v, run, {"NOMINAL", "COAST"}, t, t + 4.0)
    check_max_error(c.v, run, 0.2, t, t + 4.0, min_samples=MIN_WINDOW_TRACK)
    c.check("standby played after the kill", after["controllers"], "mpc-b" in after["controllers"], "mpc-b")
    n = run.delta(t - 0.5, t + 4.0, "controller_switches")
    c.check("controller switches", n, n >= 1, ">= 1")
    cases.append(c)

    c = case("kill a discovery server (1 of 2), restart a component (mpc-b), fail over to it", "standby", run)
    t_ds = run.t("kill -9 discovery server 0")
    t_k = run.t("kill -9 mpc-a again")
    w = run.window(t_ds, t_k + 3.0)
    after = run.window(t_k + 0.3, t_k + 1.0)
    wk = run.window(t_k, t_k + 2.0)
    add_row(c, w, w["final_state"] == "NOMINAL",
            f"mpc-b restarted with server 1 only; after mpc-a's 2nd kill the relay played {', '.join(after['controllers'])}"
            f" (gap {fmt(wk['gap_ms'], 0)} ms)")
    check_states(c.v, run, {"NOMINAL", "COAST"}, t_ds, t_k + 3.0)
    m = f.data.get("mpc_b_match_after_ready_s", {})
    c.check("restarted mpc-b's command writer matched, after ready [s] (mpc-b / relay side)",
            " / ".join("never" if m.get(k) is None else fmt(m[k], 2) for k in ("mpc-b", "relay")),
            m.get("mpc-b") is not None and m.get("relay") is not None, "both within 10 s")
    c.check("restarted mpc-b solving (odometry and reference heard), after ready [s]",
            "never" if m.get("solving") is None else fmt(m["solving"], 2), m.get("solving") is not None, "within 10 s")
    c.check("rejoined replica plays", f"{after['controllers']}; {second_kill_text(f.data.get('second_kill'))}",
            "mpc-b" in after["controllers"], "mpc-b")
    check_max_error(c.v, run, 0.2, t_ds, t_k + 3.0, min_samples=MIN_WINDOW_TRACK)
    check_gaps(c.v, run, 100, t_k, t_k + 2.0, name="command gap at that failover [ms]")
    c.check("launcher exit", f.rc, f.rc == 0, "0")
    cases.append(c)
    return cases


def mpc_cmd(controller, strength, port):
    return ["edgefly-mpc", "--config", os.path.join(CFG, "mpc.yaml"), "--set", "exclusive_ownership=true",
            "--set", f"ownership_strength={strength}", "--set", f"controller_id={controller}", "--metrics-port", str(port)]


def fly_upgrade(suite):
    """Zero downtime: mpc-b (new version, strength 30) starts beside mpc-a (10), takes over, mpc-a stops."""
    f = Flight(suite, "upgrade", "resilience-robot.yaml", dict(ds_vars(DS_BASE + 2), TRAJECTORY="circle"), 24)
    f.start()
    f.wait_for("relay ready", lambda: "relay" in f.ready, 30)
    f.spawn("mpc-a", mpc_cmd("mpc-a", 10, METRICS["mpc"]))
    t_nom = f.wait_nominal()
    base = t_nom + 7.0
    f.sleep_until(base)
    f.spawn("mpc-b", mpc_cmd("mpc-b", 30, METRICS["mpc-b"]))
    f.wait_for("relay plays mpc-b", lambda: metric(scrape(METRICS["relay"]), "edgefly_relay_active_controller",
                                                    controller="mpc-b") == 1.0, 15)
    f.event("relay plays mpc-b")
    f.sleep_until(time.time() + 2.0)
    f.signal("mpc-a", signal.SIGTERM, "SIGTERM mpc-a")
    f.extra["mpc-a"].wait(timeout=10)
    return f


def check_upgrade(f, run):
    c = case("zero-downtime upgrade: start mpc-b (strength 30) beside mpc-a (10), stop mpc-a", "upgrade", run)
    t1, t2 = run.t("start mpc-b"), run.t("SIGTERM mpc-a")
    w = run.window(t1, t2 + 3.0)
    end = run.window(t2 + 0.5, t2 + 3.0)
    add_row(c, w, w["final_state"] == "NOMINAL",
            f"relay played mpc-b {run.t('relay plays mpc-b') - t1:.1f} s after its start; mpc-a stopped by SIGTERM")
    check_states(c.v, run, {"NOMINAL"}, t1, t2 + 3.0)
    check_gaps(c.v, run, 100, t1, t2 + 3.0, name="command gap [ms]")
    check_max_error(c.v, run, 0.2, t1, t2 + 3.0, min_samples=MIN_WINDOW_TRACK)
    c.check("played at the end", end["controllers"], end["controllers"] == ["mpc-b"], "mpc-b")
    c.check("old version exit code", f.extra["mpc-a"].returncode, f.extra["mpc-a"].returncode == 0, "0 (clean stop)")
    c.check("launcher exit", f.rc, f.rc == 0, "0")
    return [c]


# The plan covers N dt = 1 s; playing 0.8 s of it before FALLBACK rides through a 0.5 s outage (the
# relay's default 0.5 s would fall back on about every other one). Used by every flight below.
COAST = "failsafe.coast_max_s=0.8"
ROGUE_S = 5.0
ROGUE_WARMUP_S = 1.2


def fly_single(suite):
    """One MPC: SIGSTOP 2 s; kill -9 and launcher restart; then a rogue floods garbage at 1 kHz."""
    f = Flight(suite, "single", "resilience-single.yaml",
               dict(ds_vars(DS_BASE + 4), TRAJECTORY="circle", RESTART_DELAY_S="1", RELAY_SET=COAST,
                    # The MPC's own odometry-age check off: whatever it solves from the backlog after SIGCONT
                    # reaches the relay, whose check (the one guarding the vehicle) must keep it off the
                    # vehicle. How much that is depends on the MPC's threads: solving in the receive thread
                    # (the default) it solves backlog samples as they are drained (29 and 36 in two runs);
                    # on its own thread it was a race with the drain (0 to ~10). Hence no bound on the
                    # count: the rogue's 1 s-old replays are what exercise rejected.stale every time.
                    MPC_SET="max_odom_age_s=0"), 38)
    f.start()
    t_nom = f.wait_nominal()
    base = t_nom + 7.0
    f.sleep_until(base)
    f.signal("mpc", signal.SIGSTOP, "SIGSTOP mpc")
    f.sleep_until(base + 2.0)
    f.signal("mpc", signal.SIGCONT, "SIGCONT mpc")
    f.sleep_until(base + 9.0)
    f.signal("mpc", signal.SIGKILL, "kill -9 mpc")
    f.wait_for("mpc restarted", lambda: f.restarts.get("mpc", 0) >= 1, 10)
    f.sleep_until(base + 17.0)
    # Scrape order makes "relay accepted <= MPC solves" exact: the MPC's window opens before the
    # relay's and closes after it, so every genuine command the relay counts was solved inside the
    # MPC's window (the other order let one command at the boundary count in one window only:
    # 690 accepted vs 689 solves in one CI run, with every rogue command rejected).
    before_mpc = scrape_list(METRICS["mpc"])
    f.data["before"] = {"relay": scrape_list(METRICS["relay"]), "mpc": before_mpc}
    f.data["rogue_report"] = os.path.join(f.run_dir, "rogue.json")
    f.spawn("rogue", ["edgefly-rogue", "--set", "rate_hz=1000", "--set", "impersonate=mpc-a",
                      "--set", f"report={f.data['rogue_report']}", "--set", f"warmup_s={ROGUE_WARMUP_S}",
                      "--duration", str(ROGUE_S + ROGUE_WARMUP_S)])
    f.extra["rogue"].wait(timeout=ROGUE_S + 20)
    f.event("rogue done")
    time.sleep(0.5)
    after_relay = scrape_list(METRICS["relay"])
    f.data["after"] = {"relay": after_relay, "mpc": scrape_list(METRICS["mpc"])}
    f.data["restarts_after_rogue"] = f.restarts.get("mpc", 0)
    return f


def scrape_list(port):
    s = scrape(port)
    return [[n, list(l), v] for (n, l), v in s.items()] if s else None


def unlist(x):
    return {(n, tuple(tuple(i) for i in l)): v for n, l, v in x} if x else None


def check_single(f, run):
    cases = []
    c = case("SIGSTOP the only MPC 2 s (hung), then SIGCONT", "single", run)
    t_stop, t_cont = run.t("SIGSTOP mpc"), run.t("SIGCONT mpc")
    w = run.window(t_stop, t_stop + 7.0)
    stale = run.delta(t_cont - 0.1, t_cont + 1.5, "rejected_stale") + run.delta(t_cont - 0.1, t_cont + 1.5, "rejected_order")
    applied_old = [float(r["rtt_ms"]) for t, r in run.timing if t_cont <= t <= t_cont + 2.0 and float(r["rtt_ms"]) > 200.0]
    add_row(c, w, w["final_state"] == "NOMINAL" and w["recovery_s"] < 6.0,
            f"NOMINAL again {w['recovery_s']:.2f} s after SIGSTOP; {stale} stale/out-of-order commands rejected after "
            f"SIGCONT (MPC's own age check off)")
    c.v.count("relay status rows in the window", w["n_status"], 20)
    c.check("relay states", w["states"], {"COAST", "FALLBACK"} <= set(w["states"]), "COAST and FALLBACK")
    check_max_error(c.v, run, 1.0, t_stop, t_stop + 7.0, min_samples=MIN_WINDOW_TRACK)
    c.check("NOMINAL again", w["final_state"], w["final_state"] == "NOMINAL", "NOMINAL", timing=True,
            window=(t_cont, t_stop + 7.0))
    c.check("no command older than validation.max_age_s applied", len(applied_old), not applied_old, "0")
    cases.append(c)

    c = case("kill -9 the only MPC (launcher restarts it)", "single", run)
    t = run.t("kill -9 mpc")
    w = run.window(t, t + 7.0)
    add_row(c, w, w["final_state"] == "NOMINAL" and w["recovery_s"] < 6.0,
            f"NOMINAL again {w['recovery_s']:.2f} s after the kill (launcher restart_delay_s 1)")
    c.v.count("relay status rows in the window", w["n_status"], 20)
    c.check("relay states", w["states"], {"COAST", "FALLBACK"} <= set(w["states"]), "COAST and FALLBACK")
    check_max_error(c.v, run, 1.0, t, t + 7.0, min_samples=MIN_WINDOW_TRACK)
    c.check("NOMINAL again", w["final_state"], w["final_state"] == "NOMINAL", "NOMINAL", timing=True,
            window=(t, t + 7.0))
    cases.append(c)

    c = case("rogue writer: garbage commands + odometry, 1 kHz each", "single", run)
    report = f.data.get("rogue_report", "")
    rep = json.load(open(report)) if os.path.exists(report) else None
    before = {k: unlist(v) for k, v in f.data.get("before", {}).items()}
    after = {k: unlist(v) for k, v in f.data.get("after", {}).items()}
    t_r0, t_r1 = run.t("start rogue") + ROGUE_WARMUP_S, run.t("rogue done")
    w = run.window(t_r0, t_r1 + 1.0)

    def d(proc, name, **labels):
        return metric(after.get(proc), name, **labels) - metric(before.get(proc), name, **labels)

    c.check("rogue report", report, rep is not None, "written")
    rej = {}
    if rep:
        # The replay kinds need the genuine traffic overheard: a kind skipped for lack of history would
        # leave its check passing on nothing (a reliable overhearing reader once matched no MPC writer).
        for topic in ("commands", "odometry"):
            heard = rep.get(f"genuine_{topic}_heard", 0)
            kinds = rep[topic]["kinds"]
            short = sorted(k for k, v in kinds.items() if v["sent"] < 0.9 * (v["sent"] + v["skipped"]))
            c.check(f"rogue {topic}: genuine samples overheard, every kind sent", f"{heard} heard, short: {short or 'none'}",
                    heard > 0 and not short, "> 0 heard; each kind >= 90 % of its ticks")
        sent = rep["commands"]["by_expected_reason"]
        for k in ("nonfinite", "stale", "order", "range", "coverage"):
            rej[k] = int(d("relay", "edgefly_relay_commands_rejected_total", reason=k))
        # nonfinite and range cannot turn into another reason; stale/order/coverage can (a replay delayed
        # past validation.max_age_s is stale, not out of order), so those three are checked together.
        # A replay >= 1 s old is past validation.max_age_s however it is delayed, and the age check comes
        # before the order check: these must all be counted stale (the SIGSTOP case cannot promise any).
        for k in ("nonfinite", "range", "stale"):
            c.check(f"relay commands rejected.{k} (rogue sent {sent.get(k, 0)})", rej[k], rej[k] >= 0.9 * sent.get(k, 0),
                    ">= 90 % of sent")
        n = sum(sent.get(k, 0) for k in ("stale", "order", "coverage"))
        got = rej["stale"] + rej["order"] + rej["coverage"]
        c.check(f"relay commands rejected.stale+order+coverage (rogue sent {n})", got, got >= 0.9 * n, ">= 90 % of sent")
        n, got = rep["commands"]["total"], sum(rej.values())
        c.check(f"relay commands rejected, all reasons (rogue sent {n})", got, got >= 0.9 * n, ">= 90 % of sent")
        sent = rep["odometry"]["by_expected_reason"]
        for k in ("nonfinite", "order", "range", "future"):  # future: the stamp-jump check, clocks independent
            got = d("mpc", "edgefly_mpc_odom_rejected_total", reason=k)
            c.check(f"mpc odometry rejected.{k} (rogue sent {sent.get(k, 0)})", int(got), got >= 0.9 * sent.get(k, 0),
                    ">= 90 % of sent")
        n = rep["odometry"]["total"]
        got = d("relay", "edgefly_relay_odom_rejected")
        c.check(f"relay odometry rejected (rogue sent {n})", int(got), got >= 0.9 * n, ">= 90 % of sent")
        acc, solves = d("relay", "edgefly_relay_commands_accepted_total"), d("mpc", "edgefly_mpc_solves_total")
        c.check("relay accepted <= genuine MPC solves", f"{int(acc)} <= {int(solves)}", acc <= solves, "no rogue command accepted")
    # What reached the vehicle: the relay's output, every sample finite and within vehicle.* limits.
    outs = [r for t, r in run.att if t_r0 <= t <= t_r1]
    bad = [r for r in outs
           if not all(math.isfinite(float(r[k])) for k in ("roll_rad", "pitch_rad", "yaw_rate_rad_s", "thrust_n"))
           or abs(float(r["roll_rad"])) > 0.6 + 1e-9 or abs(float(r["pitch_rad"])) > 0.6 + 1e-9
           or not (2.0 * 1.5 - 1e-6 <= float(r["thrust_n"]) <= 20.0 * 1.5 + 1e-6)]
    c.check("relay outputs during the flood", f"{len(outs)} samples, {len(bad)} bad", bool(outs) and not bad,
            "all finite, within limits")
    check_states(c.v, run, {"NOMINAL", "COAST"}, t_r0, t_r1 + 1.0)
    check_max_error(c.v, run, 0.2, t_r0, t_r1 + 1.0, min_samples=MIN_WINDOW_TRACK)
    c.check("no crash: MPC restarts during the flood", f.data.get("restarts_after_rogue", 0) - 1,
            f.data.get("restarts_after_rogue", 0) == 1, "0")
    c.check("rogue exit code", f.extra["rogue"].returncode, f.extra["rogue"].returncode == 0, "0")
    c.check("launcher exit", f.rc, f.rc == 0, "0 (no process died)")
    add_row(c, w, w["final_state"] == "NOMINAL",
            f"{rep['commands']['total'] if rep else '?'} commands + {rep['odometry']['total'] if rep else '?'} odometry "
            f"sent; relay rejected {rej}; {run.polluted} rogue odometry rows kept out of the error")
    cases.append(c)
    return cases


OUTAGE_START_S = 14.0  # on the emulator's clock: well after the ramp-in


def fly_outage(suite, outage_s, name):
    f = Flight(suite, name, "resilience-link.yaml",
               dict(OUTAGE_START_S=str(OUTAGE_START_S), OUTAGE_S=str(outage_s), RELAY_SET=COAST,
                    TRAJECTORY="circle"), 24)
    f.data["outage_s"] = outage_s
    f.start()
    f.wait_for("link started", lambda: f.line_after(r"\| started link"), 20)
    f.events.append(("outage", f.line_after(r"\| started link") + int(OUTAGE_START_S * 1e9)))
    return f


def check_outage(f, run):
    outage_s = f.data["outage_s"]
    c = case(f"link outage {outage_s} s, both directions", f.name, run)
    # The emulator schedules the outage on its own clock (OUTAGE_START_S after it started, a few
    # hundred ms after the launcher printed "started link"): take the largest command gap near there.
    t_est = run.t("outage")
    near = [(b[0] - a[0], a[0]) for a, b in zip(run.timing, run.timing[1:]) if t_est - 1.0 <= a[0] <= t_est + 2.0]
    gap_s, t = max(near) if near else (0.0, t_est)
    w = run.window(t, t + outage_s + 4.0)
    back = next((tt for tt, r in run.status if tt >= t + outage_s and r["state"] == "NOMINAL"), float("inf"))
    w["gap_ms"] = gap_s * 1e3
    add_row(c, w, w["final_state"] == "NOMINAL",
            f"NOMINAL again {back - (t + outage_s):.2f} s after the link came back; failsafe.coast_max_s 0.8 "
            f"(the plan covers 1 s)")
    c.v.count("commands accepted around the outage", len(near) + 1, 100)
    c.check("outage after the ramp-in", fmt(t, 1), t >= 8.0, ">= 8 s (recorder time)")
    t_end = t + outage_s + 4.0
    if outage_s < 0.8:
        check_states(c.v, run, {"NOMINAL", "COAST"}, t, t_end, name="relay states (ride-through)")
        check_max_error(c.v, run, 0.3, t, t_end, min_samples=MIN_WINDOW_TRACK)
    else:
        c.v.count("relay status rows in the window", w["n_status"], 20)
        c.check("relay states", w["states"], "FALLBACK" in w["states"], "FALLBACK")
        check_states(c.v, run, set(STATE_NAMES) - {"LAND"}, t, t_end, name="relay never LAND")
    lo, hi = outage_s * 1e3 * 0.8, outage_s * 1e3 + 300
    gap = w["gap_ms"]
    c.check("command gap [ms], at least the outage", fmt(gap, 0), gap >= lo, f">= {lo:.0f}")
    c.check("command gap [ms], and no longer", fmt(gap, 0), gap <= hi, f"<= {hi:.0f}", timing=True,
            window=(t - 0.05, t + gap_s + 0.05), need_ms=gap - hi)
    late = back - (t + outage_s)
    c.check("NOMINAL again after the link is back [s]", fmt(late, 2), late <= 1.0, "<= 1.0", timing=True,
            window=(t + outage_s, min(back, t_end)), need_ms=(late - 1.0) * 1e3)
    c.check("launcher exit", f.rc, f.rc == 0, "0")
    return [c]


def fly_lossy(suite):
    f = Flight(suite, "lossy", "resilience-link.yaml",
               dict(LOSS_PCT="20", JITTER_MS="50", DISTRIBUTION="normal", TRAJECTORY="circle", RELAY_SET=COAST,
                    # 50 ms of jitter in a FIFO link (preserve_order) makes the delay ~150 ms: commands may
                    # be that old, and a plan the MPC starts at the median delay may arrive well before it.
                    RELAY_SET2="validation.max_age_s=0.4", RELAY_SET3="validation.early_tolerance_s=0.15"), 38)
    f.start()
    return f


def check_lossy(f, run):
    c = case("20 % loss + 50 ms jitter both ways, 30 s after the ramp", "lossy", run)
    s = run.summary or {}
    rms = num(s.get("tracking", {}).get("rms_error_after_ramp_m"))
    settle = run.t_settled()
    w = run.window(settle, 1e9)
    rtt = s.get("timing", {}).get("rtt_ms", {})
    add_row(c, w, w["final_state"] == "NOMINAL",
            f"RMS {fmt(rms)} m; RTT median {fmt(rtt.get('median', float('nan')), 1)} ms, p99 "
            f"{fmt(rtt.get('p99', float('nan')), 1)} ms; relay rejected {s.get('relay', {}).get('rejected')}; "
            f"relay validation.max_age_s 0.4, early_tolerance_s 0.15")
    # Counts before bounds: at 20 % loss each way ~64 % of the 100 Hz cycles close (~1900 commands in 30 s).
    if c.v.count("tracking samples after the ramp-in", w["n_track"], MIN_TRACK_SAMPLES):
        c.check("RMS error after ramp [m]", fmt(rms) if math.isfinite(rms) else "no value (empty set)", rms <= 0.15, "<= 0.15")
    c.v.count("commands accepted after the ramp-in", w["n_commands"], 1000)
    c.check("flight after the ramp [s]", fmt(num(s.get("duration_s")) - settle, 1), num(s.get("duration_s")) - settle >= 29,
            ">= 29")
    check_states(c.v, run, set(STATE_NAMES) - {"LAND"}, settle, math.inf, name="relay never LAND")
    c.check("launcher exit", f.rc, f.rc == 0, "0")
    return [c]


# name: [(fly, check), ...] -- one flight each
FLIGHTS = {
    "standby": [(fly_standby, check_standby)],
    "upgrade": [(fly_upgrade, check_upgrade)],
    "single": [(fly_single, check_single)],
    "outage": [(lambda s: fly_outage(s, 0.5, "outage-short"), check_outage),
               (lambda s: fly_outage(s, 3.0, "outage-long"), check_outage)],
    "lossy": [(fly_lossy, check_lossy)],
}
CHECKS = {"standby": check_standby, "upgrade": check_upgrade, "single": check_single, "outage-short": check_outage,
          "outage-long": check_outage, "lossy": check_lossy}


class Suite:
    def __init__(self, bin_dir, verbose, nice):
        self.bin, self.verbose, self.nice = bin_dir, verbose, nice
        self.flights = 0

    def renice(self):
        """In the child before exec: the flight's processes (and everything the launcher starts) run at
        this niceness, so compilers sharing the CI runner do not starve the 100 Hz loop. The faults are
        what is under test here, not the neighbours' builds."""
        if self.nice:
            try:
                os.nice(self.nice)
            except OSError:
                pass  # not permitted (not root): run at the default priority


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.environ.get("EDGEFLY_BIN", os.path.join(ROOT, "build", "bin")))
    ap.add_argument("--only", default=os.environ.get("RESILIENCE_ONLY", ",".join(FLIGHTS)))
    ap.add_argument("--out", help="also write the table (markdown) and the checks (JSON next to it)")
    ap.add_argument("--verbose", action="store_true", help="echo every launcher line")
    ap.add_argument("--nice", type=int, default=int(os.environ.get("RESILIENCE_NICE", "-10" if os.geteuid() == 0 else "0")),
                    help="niceness of the flight's processes (default -10 as root, else 0; 0 = as the suite)")
    ap.add_argument("--recheck", nargs="*", metavar="RUN_DIR", help="re-run the checks on finished flights' run folders")
    ap.add_argument("--wait-ports-s", type=float, default=float(os.environ.get("RESILIENCE_WAIT_PORTS_S", "300")))
    a = ap.parse_args()
    for exe in ([] if a.recheck else ["edgefly-launch", "edgefly-mpc", "edgefly-command-relay", "edgefly-rogue", "edgefly-link-emulator"]):
        if not os.access(os.path.join(a.bin, exe), os.X_OK):
            print(f"resilience: {exe} not found in {a.bin} (build it, or pass --bin / EDGEFLY_BIN)")
            return 2
    suite = Suite(os.path.abspath(a.bin), a.verbose, a.nice)
    global MONITOR
    MONITOR = stalls.load_monitor()
    log(f"stall monitor: {MONITOR.path} ({MONITOR.header.get('policy')})" if MONITOR else
        "no stall monitor (EDGEFLY_STALL_LOG unset): every timing failure is a FAIL")
    cases = []
    t_start = time.time()
    if a.recheck:
        for d in a.recheck:
            f = Flight.load(suite, os.path.abspath(d))
            cases += CHECKS[f.name](f, Run(f))
    for name in ([] if a.recheck else a.only.split(",")):
        for fly, check in FLIGHTS[name]:
            for attempt in (1, 2):
                wait_quiet(sorted(set(METRICS.values())), a.wait_ports_s)
                t0 = time.time()
                f, got = None, []
                try:
                    f = fly(suite)
                    run = f.finish()
                    got = check(f, run)
                except Exception as e:  # a flight that cannot run or be checked is a failed case in the table
                    if f is not None and f.launcher is not None and f.launcher.poll() is None:
                        f.launcher.send_signal(signal.SIGTERM)
                        f.launcher.wait(timeout=30)
                    c = Case(f"{name}: flight failed ({type(e).__name__}: {e})", name)
                    c.v.check("flight", str(e), False, "runs")
                    got = [c]
                log(f"{name}: {time.time() - t0:.0f} s")
                # The flight is flown once more only when its cases' every failure is a timing check
                # whose window overlapped a measured host stall (test/tools/stalls.py); a FAIL stands.
                stalled = [c for c in got if c.stalled]
                failed = [c for c in got if not c.ok and not c.stalled]
                again = bool(stalled) and not failed and attempt == 1
                for c in stalled:
                    for chk in c.v.failed():
                        stalls.summary_line(f"STALL: system.resilience: {c.fault}: {chk.name}, {chk.why} "
                                            f"(flight {name}, attempt {attempt}{'; flown once more' if again else ''})")
                if again:
                    log(f"{name}: every failure overlapped a measured host stall: flying it once more")
                    continue
                for c in stalled:
                    if attempt == 2:
                        c.v.check("stalled twice: not judged", "STALL on both flights", False, "a judged flight")
                        stalls.summary_line(f"FAIL: system.resilience: {c.fault}: stalled twice: not judged")
                    c.row["note"] = (c.row.get("note", "") + " (STALL)").strip()
                if attempt == 2:
                    for c in got:
                        c.row["note"] = (c.row.get("note", "") + " (second flight: the first one's failures were "
                                         "host stalls)").strip()
                cases += got
                break
    print()
    for c in cases:
        print(f"{c.result.upper()} {c.fault}")
        for chk in c.checks:
            print(" " + chk.line())
    print()
    print(table(cases))
    print(f"\nresilience: {sum(c.ok for c in cases)}/{len(cases)} cases passed in {time.time() - t_start:.0f} s")
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out, "w") as fh:
            fh.write(table(cases) + "\n")
        with open(os.path.splitext(a.out)[0] + ".json", "w") as fh:
            json.dump([{"fault": c.fault, "flight": c.flight, "ok": c.ok, "row": c.row,
                        "checks": [{"what": k.name, "value": str(k.value), "ok": k.ok, "verdict": k.verdict,
                                    "bound": k.bound, "timing": k.timing, "why": k.why} for k in c.checks]}
                       for c in cases], fh, indent=2, default=str)
    return 0 if cases and all(c.ok for c in cases) else 1


if __name__ == "__main__":
    sys.exit(main())
