#!/usr/bin/env python3
"""Parts of a flight's tracking error (docs/results.md "What the compensated loop's extra error is"):
radial / along-track / vertical mean and sd after the ramp-in, from each run folder's tracking.csv.
  scripts/tolerance/error_parts.py RUN_DIR [RUN_DIR ...]"""
import sys, os, math, statistics
from tracking_rows import rows_after_ramp
for run in sys.argv[1:]:
    rows = rows_after_ramp(run)
    cx = statistics.fmean(r[4] for r in rows); cy = statistics.fmean(r[5] for r in rows)
    rad, tan, ver = [], [], []
    for a, b in zip(rows, rows[1:]):
        ex, ey, ez = a[1]-a[4], a[2]-a[5], a[3]-a[6]
        ux, uy = a[4]-cx, a[5]-cy; n = math.hypot(ux, uy); ux, uy = ux/n, uy/n
        rad.append(ex*ux + ey*uy); tan.append(-ex*uy + ey*ux); ver.append(ez)
    f = lambda v: f"mean {statistics.fmean(v):+.3f} sd {statistics.pstdev(v):.3f}"
    print(f"{os.path.basename(run):26s} radial {f(rad)} | along {f(tan)} | vertical {f(ver)}")
