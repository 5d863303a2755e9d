#!/usr/bin/env python3
"""thread_cpu: CPU and wake-ups per thread of a running process, from /proc (a measuring tool).

  test/tools/thread_cpu.py edgefly-mpc --seconds 20 --settle 10 &
  scripts/fly --no-setup --duration 35

Waits (up to 60 s) for a process whose comm is NAME, lets it settle, then samples every thread's
utime/stime (/proc/PID/task/TID/stat) and voluntary context switches (= wake-ups) over the window.
Prints one row per thread, busiest first, in % of one core. Fast DDS does not name its threads, so
tell them apart by their wake-up rate (e.g. the 100 Hz solve loop, the receive thread: one wake-up
per sample received).
"""
import argparse
import os
import sys
import time


def pid_of(name):
    for p in os.listdir("/proc"):
        if p.isdigit():
            try:
                if open(f"/proc/{p}/comm").read().strip() == name[:15]:
                    return p
            except OSError:
                pass
    return None


def snapshot(pid):
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            stat = open(f"/proc/{pid}/task/{tid}/stat").read()
            fields = stat[stat.rindex(")") + 2:].split()
            status = open(f"/proc/{pid}/task/{tid}/status").read()
            vol = next(int(l.split()[1]) for l in status.splitlines() if l.startswith("voluntary_ctxt_switches"))
            out[tid] = (int(fields[11]), int(fields[12]), vol)  # utime, stime (ticks), wake-ups
        except (OSError, StopIteration, ValueError):
            pass
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("name", help="process name (comm), e.g. edgefly-mpc")
    ap.add_argument("--seconds", type=float, default=20.0, help="sampling window [s]")
    ap.add_argument("--settle", type=float, default=8.0, help="wait after the process appears [s]")
    a = ap.parse_args()
    deadline = time.time() + 60
    pid = None
    while pid is None and time.time() < deadline:
        pid = pid_of(a.name)
        time.sleep(0.5)
    if pid is None:
        sys.exit(f"thread_cpu: no process '{a.name}' within 60 s")
    time.sleep(a.settle)
    first, t0 = snapshot(pid), time.time()
    time.sleep(a.seconds)
    last, dt = snapshot(pid), time.time() - t0
    hz = os.sysconf("SC_CLK_TCK")
    rows = []
    for tid, (u, s, v) in last.items():
        u0, s0, v0 = first.get(tid, (0, 0, 0))
        rows.append((tid, (u - u0) / hz / dt * 100, (s - s0) / hz / dt * 100, (v - v0) / dt))
    rows.sort(key=lambda r: -(r[1] + r[2]))
    print(f"{a.name} (pid {pid}), {dt:.1f} s, % of one core")
    for tid, us, sy, w in rows:
        print(f"  thread {tid:>8}  us {us:5.2f}  sy {sy:5.2f}  wake-ups/s {w:7.1f}")
    print(f"  total           us {sum(r[1] for r in rows):5.2f}  sy {sum(r[2] for r in rows):5.2f}")


if __name__ == "__main__":
    main()
