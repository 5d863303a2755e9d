#!/usr/bin/env python3
"""edgefly fleet benchmark: how many vehicles one box keeps at 100 Hz.

For each N: a Fast DDS discovery server, edgefly-mpc-fleet --vehicles N (edge) and
edgefly-fleet-sim --vehicles N (robot) closed over real DDS on loopback, bounded to --duration
seconds. Reports per vehicle T_exec and RTT median/p99 (the relay's timing chain), deadline misses
(cycles whose command came later than one period, or never), RMS tracking error after the ramp-in,
relay final state, and the CPU of the edge and robot processes (and of everything else on the host,
measured over the same window). Prints a table and writes JSON. A vehicle count passes when every
vehicle ran at the odometry rate (>= 99 % of the expected cycles classified), has < --max-miss
deadline misses, ends NOMINAL and never reaches FALLBACK/LAND.

  components/fleet/bench/fleet_bench.py --bin build/bin --vehicles 1,2,4,8,16,32 --duration 20 \
      --json runs/fleet-bench.json
"""
import argparse
import datetime
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.realpath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
CLK_TCK = os.sysconf("SC_CLK_TCK")


def proc_cpu_s(pid):
    """utime + stime of a process (all threads) [s], None when gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / CLK_TCK
    except (OSError, IndexError, ValueError):
        return None


def host_cpu():
    """(busy, total) jiffies over all cores."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + v[4]
    return sum(v) - idle, sum(v)


def port_in_use(port):
    try:
        out = subprocess.run(["ss", "-ltnuH"], capture_output=True, text=True, timeout=5).stdout
    except (OSError, subprocess.SubprocessError):
        return False
    return any(line.split()[4].endswith(f":{port}") for line in out.splitlines() if len(line.split()) > 4)


def wait_log(path, text, timeout_s):
    t_end = time.time() + timeout_s
    while time.time() < t_end:
        try:
            with open(path, errors="replace") as f:
                if text in f.read():
                    return True
        except OSError:
            pass
        time.sleep(0.05)
    return False


def stop(p, timeout_s=10):
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout_s)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def run_one(a, n, run_dir):
    os.makedirs(run_dir, exist_ok=True)
    env = dict(os.environ, ROS_DISCOVERY_SERVER=f"127.0.0.1:{a.ds_port}")
    if a.no_profile:
        env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    logs = {k: open(os.path.join(run_dir, f"{k}.log"), "w") for k in ("discovery", "mpc_fleet", "fleet_sim")}
    procs = []
    try:
        ds = subprocess.Popen(["fastdds", "discovery", "-i", "0", "-l", "127.0.0.1", "-p", str(a.ds_port)],
                              stdout=logs["discovery"], stderr=subprocess.STDOUT, env=env, start_new_session=True)
        procs.append(ds)
        if not wait_log(logs["discovery"].name, "Server is running", 15):
            raise RuntimeError(f"discovery server on port {a.ds_port} did not start (see {run_dir}/discovery.log)")
        base = ["--config", a.mpc_base_config] if a.mpc_base_config else []
        mpc_cmd = [os.path.join(a.bin, "edgefly-mpc-fleet")] + base + ["--config", a.mpc_config, "--vehicles", str(n),
                   "--set", f"workers={a.workers}", "--set", f'sched.worker_cpus="{a.worker_cpus}"',
                   "--set", f"sched.policy={a.policy}", "--set", f"sched.priority={a.priority}",
                   "--set", f"sched.scope={a.scope}",
                   "--set", f"horizon_steps={a.horizon}", "--set", f"solver={a.solver}",
                   "--set", f"output_json={run_dir}/mpc_fleet.json", "--duration", str(a.duration + 30),
                   "--log-level", "warn"] + sum((["--set", s] for s in a.mpc_set), [])
        mpc = subprocess.Popen(mpc_cmd, stdout=logs["mpc_fleet"], stderr=subprocess.STDOUT, env=env, start_new_session=True)
        procs.append(mpc)
        sim_cmd = [os.path.join(a.bin, "edgefly-fleet-sim"), "--config", a.sim_config, "--vehicles", str(n),
                   "--set", f"output_dir={run_dir}", "--set", f"stagger={'true' if a.stagger else 'false'}",
                   "--set", f'sched.worker_cpus="{a.sim_cpus}"', "--duration", str(a.duration),
                   "--set", f"sched.policy={a.policy}", "--set", f"sched.priority={a.priority}",
                   "--set", f"sched.scope={a.scope}",
                   "--log-level", "info"] + sum((["--set", s] for s in a.sim_set), [])
        sim = subprocess.Popen(sim_cmd, stdout=logs["fleet_sim"], stderr=subprocess.STDOUT, env=env, start_new_session=True)
        procs.append(sim)
        # CPU over the window the sim runs (its duration), sampled from /proc: the three processes
        # and the whole host (the difference is everyone else's load on this shared machine).
        t0 = time.time()
        c0 = {k: proc_cpu_s(p.pid) for k, p in (("mpc", mpc), ("sim", sim), ("ds", ds))}
        h0 = host_cpu()
        time.sleep(max(1.0, a.duration - 0.5))
        c1 = {k: proc_cpu_s(p.pid) for k, p in (("mpc", mpc), ("sim", sim), ("ds", ds))}
        h1 = host_cpu()
        t1 = time.time()
        rc_sim = sim.wait(a.duration + 60)
        stop(mpc)
        rc_mpc = mpc.returncode
    finally:
        for p in reversed(procs):
            stop(p)
        for f in logs.values():
            f.close()
    wall = t1 - t0
    cores = os.cpu_count() or 1

    def pct(k):
        return None if c0[k] is None or c1[k] is None else 100.0 * (c1[k] - c0[k]) / wall

    host_busy = 100.0 * (h1[0] - h0[0]) / max(1, h1[1] - h0[1]) * cores  # percent of one core, all cores summed
    ours = sum(v for v in (pct("mpc"), pct("sim"), pct("ds")) if v is not None)
    cpu = {"mpc_fleet_pct": pct("mpc"), "fleet_sim_pct": pct("sim"), "discovery_pct": pct("ds"),
           "host_busy_pct": host_busy, "others_pct": host_busy - ours, "cores": cores, "window_s": wall,
           "loadavg_1m": os.getloadavg()[0]}
    if rc_sim != 0 or rc_mpc != 0:
        raise RuntimeError(f"N={n}: fleet-sim exit {rc_sim}, mpc-fleet exit {rc_mpc} (see {run_dir}/*.log)")
    with open(os.path.join(run_dir, "fleet_sim.json")) as f:
        sim_j = json.load(f)
    mpc_j = {}
    if os.path.exists(os.path.join(run_dir, "mpc_fleet.json")):
        with open(os.path.join(run_dir, "mpc_fleet.json")) as f:
            mpc_j = json.load(f)
    return evaluate(a, n, sim_j, mpc_j, cpu)


def evaluate(a, n, sim_j, mpc_j, cpu):
    vehicles = []
    for ns, v in sim_j["vehicles"].items():
        d, t, tr, rel = v["deadline"], v["timing"], v["tracking"], v["relay"]
        m = mpc_j.get("vehicles", {}).get(ns, {})
        row = {"ns": ns, "cycles": d["cycles"], "misses": d["misses"], "late": d["late"], "missed": d["missed"],
               "miss_fraction": d["miss_fraction"], "t_exec_median_ms": t["t_exec_ms"]["median"],
               "t_exec_p99_ms": t["t_exec_ms"]["p99"], "rtt_median_ms": t["rtt_ms"]["median"],
               "rtt_p99_ms": t["rtt_ms"]["p99"], "rtt_samples": t["rtt_ms"]["count"],
               "solve_median_ms": t["solve_ms"]["median"],
               "solve_p99_ms": t["solve_ms"]["p99"], "rms_after_ramp_m": tr["rms_error_after_ramp_m"],
               "samples_after_ramp": tr["samples_after_ramp"], "final_state": rel["final_state"],
               "states": rel["state_sequence"], "max_command_gap_ms": rel["max_command_gap_ms"],
               "queue_p99_ms": m.get("queue_ms", {}).get("p99"), "safe_plans": m.get("safe_plans")}
        # "At 100 Hz": the vehicle ticked and was answered for (almost) every period of its window.
        row["rate_ok"] = d["expected_cycles"] > 0 and d["cycles"] >= 0.99 * d["expected_cycles"]
        row["ok"] = (row["rate_ok"] and d["miss_fraction"] < a.max_miss and rel["final_state"] == "NOMINAL"
                     and not ({"FALLBACK", "LAND", "DISARMED"} & set(rel["state_sequence"]))
                     and tr["samples_after_ramp"] > 0 and tr["rms_error_after_ramp_m"] is not None
                     and tr["rms_error_after_ramp_m"] <= a.rms_max)
        vehicles.append(row)

    def worst(key):
        vals = [v[key] for v in vehicles if v[key] is not None]
        return max(vals) if vals else None

    def median(key):  # a vehicle with no sample has null figures (summary.json): not in the median
        vals = [v[key] for v in vehicles if v[key] is not None]
        return statistics.median(vals) if vals else None

    total_cycles = sum(v["cycles"] for v in vehicles)
    total_misses = sum(v["misses"] for v in vehicles)
    proc = sim_j.get("process", {})
    return {"vehicles": n, "ok": all(v["ok"] for v in vehicles), "vehicles_ok": sum(v["ok"] for v in vehicles),
            "t_exec_median_ms": median("t_exec_median_ms"),
            "t_exec_p99_ms_worst": worst("t_exec_p99_ms"),
            "rtt_median_ms": median("rtt_median_ms"),
            "rtt_p99_ms_worst": worst("rtt_p99_ms"),
            "deadline_misses": total_misses, "cycles": total_cycles,
            "miss_fraction": total_misses / total_cycles if total_cycles else 1.0,
            "miss_fraction_worst": worst("miss_fraction"),
            "rms_after_ramp_m_worst": worst("rms_after_ramp_m"),
            "final_states": sorted({v["final_state"] for v in vehicles}),
            "sim_tick_lateness_p99_ms": proc.get("tick_lateness_ms", {}).get("p99"),
            "sim_overrun_cycles": proc.get("overrun_cycles"),
            "cpu": cpu, "per_vehicle": vehicles,
            "mpc_process": mpc_j.get("process")}


def fmt(v, spec):
    return "-" if v is None else format(v, spec)


def table(results):
    hdr = ("| N | ok | T_exec med / p99* [ms] | RTT med / p99* [ms] | misses (fraction, worst veh.) | RMS* [m] "
           "| edge CPU [%] | robot CPU [%] | others [%] |")
    lines = [hdr, "|" + "---|" * 9]
    for r in results:
        c = r["cpu"]
        lines.append(
            f"| {r['vehicles']} | {'yes' if r['ok'] else 'NO (' + str(r['vehicles_ok']) + ' ok)'} "
            f"| {fmt(r['t_exec_median_ms'], '.2f')} / {fmt(r['t_exec_p99_ms_worst'], '.2f')} "
            f"| {fmt(r['rtt_median_ms'], '.2f')} / {fmt(r['rtt_p99_ms_worst'], '.2f')} "
            f"| {r['deadline_misses']}/{r['cycles']} ({100 * r['miss_fraction']:.3f} %, {100 * (r['miss_fraction_worst'] or 0):.3f} %) "
            f"| {fmt(r['rms_after_ramp_m_worst'], '.3f')} | {fmt(c['mpc_fleet_pct'], '.0f')} | {fmt(c['fleet_sim_pct'], '.0f')} "
            f"| {fmt(c['others_pct'], '.0f')} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"), help="folder with the edgefly executables")
    ap.add_argument("--vehicles", default="1,2,4,8,16,32", help="comma-separated fleet sizes")
    ap.add_argument("--duration", type=float, default=20.0, help="[s] per fleet size (the fleet sim's --duration)")
    ap.add_argument("--ds-port", type=int, default=11931)
    ap.add_argument("--workers", type=int, default=2, help="edge solver threads (0 = one per vehicle)")
    ap.add_argument("--worker-cpus", default="", help='pin the edge solver threads, e.g. "0,1"')
    ap.add_argument("--sim-cpus", default="", help="pin the robot sim thread, e.g. 1")
    ap.add_argument("--policy", default="other", choices=["other", "fifo", "rr"], help="scheduling of the edge workers and the robot sim thread")
    ap.add_argument("--priority", type=int, default=0, help="with fifo/rr (edge workers and robot sim thread)")
    ap.add_argument("--scope", default="workers", choices=["workers", "process"],
                    help="process: the priority also covers the DDS threads of both processes")
    ap.add_argument("--horizon", type=int, default=100, help="MPC horizon N")
    ap.add_argument("--solver", default="riccati")
    ap.add_argument("--no-stagger", dest="stagger", action="store_false", help="tick all vehicles at the same instant")
    ap.add_argument("--rate-hz", type=float, default=100.0)
    ap.add_argument("--max-miss", type=float, default=0.001, help="deadline-miss fraction a vehicle may have")
    ap.add_argument("--rms-max", type=float, default=0.10, help="[m] RMS error after the ramp a vehicle may have")
    ap.add_argument("--mpc-base-config", default=os.path.join(ROOT, "bringup", "uav1", "mpc.yaml"),
                    help="loaded before --mpc-config: the shipped vehicle's MPC config and identified model ('' = the generic model)")
    ap.add_argument("--mpc-config", default=os.path.join(ROOT, "components", "fleet", "config", "mpc_fleet.yaml"))
    ap.add_argument("--sim-config", default=os.path.join(ROOT, "components", "fleet", "config", "fleet_sim.yaml"))
    ap.add_argument("--mpc-set", action="append", default=[], help="extra KEY=VALUE for edgefly-mpc-fleet")
    ap.add_argument("--sim-set", action="append", default=[], help="extra KEY=VALUE for edgefly-fleet-sim")
    ap.add_argument("--no-profile", action="store_true", help="ignore FASTRTPS_DEFAULT_PROFILES_FILE")
    ap.add_argument("--run-dir", default=None, help="folder for the runs (default runs/fleet-bench-<time>)")
    ap.add_argument("--json", default=None, help="write the results here (default <run-dir>/fleet_bench.json)")
    a = ap.parse_args()
    sizes = [int(x) for x in a.vehicles.split(",") if x.strip()]
    run_dir = a.run_dir or os.path.join("runs", "fleet-bench-" + datetime.datetime.now().strftime("%Y%m%d-%H%M%S"))
    for exe in ("edgefly-mpc-fleet", "edgefly-fleet-sim"):
        if not os.access(os.path.join(a.bin, exe), os.X_OK):
            sys.exit(f"fleet_bench: {a.bin}/{exe} not found (build it: cmake --build <dir> --target {exe}; or --bin DIR)")
    if shutil.which("fastdds") is None:
        sys.exit("fleet_bench: 'fastdds' (the discovery server tool) is not on PATH")
    if port_in_use(a.ds_port):
        sys.exit(f"fleet_bench: port {a.ds_port} is in use: pick another with --ds-port")
    results = []
    started = time.time()
    for n in sizes:
        print(f"fleet_bench: N = {n} for {a.duration:.0f} s ...", flush=True)
        r = run_one(a, n, os.path.join(run_dir, f"n{n:03d}"))
        results.append(r)
        print(f"  {'ok' if r['ok'] else 'FAIL'}: misses {r['deadline_misses']}/{r['cycles']}, RTT p99 (worst) "
              f"{fmt(r['rtt_p99_ms_worst'], '.2f')} ms, RMS (worst) {fmt(r['rms_after_ramp_m_worst'], '.3f')} m, "
              f"edge {fmt(r['cpu']['mpc_fleet_pct'], '.0f')} % robot {fmt(r['cpu']['fleet_sim_pct'], '.0f')} % "
              f"others {fmt(r['cpu']['others_pct'], '.0f')} %", flush=True)
    passing = [r["vehicles"] for r in results if r["ok"]]
    # The largest N such that it and every smaller size tested passed.
    largest = 0
    for r in results:
        if not r["ok"]:
            break
        largest = r["vehicles"]
    cmdline = " ".join([os.path.relpath(sys.argv[0]) if os.path.isabs(sys.argv[0]) else sys.argv[0]] + sys.argv[1:])
    out = {"command": cmdline, "started": datetime.datetime.fromtimestamp(started).isoformat(timespec="seconds"),
           "host": {"cores": os.cpu_count(), "loadavg_at_end": os.getloadavg()},
           "settings": {k: v for k, v in vars(a).items() if k not in ("mpc_set", "sim_set")} |
                       {"mpc_set": a.mpc_set, "sim_set": a.sim_set},
           "largest_passing_vehicles": largest, "passing": passing, "results": results}
    path = a.json or os.path.join(run_dir, "fleet_bench.json")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(out, f, indent=2)
    print()
    print(table(results))
    print(f"\n*: worst vehicle. Largest N with every vehicle at {a.rate_hz:.0f} Hz, < {100 * a.max_miss:.1f} % deadline "
          f"misses, NOMINAL, RMS <= {a.rms_max} m: {largest}   (JSON: {path})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
