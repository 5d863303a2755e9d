#!/usr/bin/env python3
"""The time shift (-150..150 ms, 5 ms steps) that best aligns a flight's path with its reference, after
the ramp-in, and the RMS error left (docs/results.md "What the compensated loop's extra error is").
  scripts/tolerance/time_shift.py RUN_DIR [RUN_DIR ...]"""
import sys, os, math, bisect
from tracking_rows import rows_after_ramp
def interp(ts, vs, x):
    i = bisect.bisect_left(ts, x)
    if i <= 0: return vs[0]
    if i >= len(ts): return vs[-1]
    a = (x - ts[i-1]) / (ts[i] - ts[i-1])
    return vs[i-1] + a * (vs[i] - vs[i-1])
for run in sys.argv[1:]:
    rows = rows_after_ramp(run)
    ts = [r[0] for r in rows]
    refs = [[r[4+i] for r in rows] for i in range(3)]
    def rms(d):
        s = n = 0
        for r in rows:
            x = r[0] + d
            if x <= ts[0] or x >= ts[-1]: continue
            s += sum((r[1+i] - interp(ts, refs[i], x))**2 for i in range(3)); n += 1
        return math.sqrt(s / n)
    best = min(((d/1000.0, rms(d/1000.0)) for d in range(-150, 151, 5)), key=lambda x: x[1])
    print(f"{os.path.basename(run):28s} rms {rms(0):.3f}  best shift {1e3*best[0]:+5.0f} ms -> rms {best[1]:.3f}")
