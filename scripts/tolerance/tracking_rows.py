"""A run folder's tracking.csv rows after the ramp-in, for error_parts.py and time_shift.py:
[t_s, x, y, z, x_ref, y_ref, z_ref] from 6.5 s after the first row (the 5 s ramp-in and the
0.5 s start delay, plus 1 s)."""
import csv

COLUMNS = ("t_s", "x_m", "y_m", "z_m", "x_ref_m", "y_ref_m", "z_ref_m")
AFTER_FIRST_ROW_S = 6.5


def rows_after_ramp(run_dir):
    with open(run_dir + "/tracking.csv") as f:
        rows = [[float(r[k]) for k in COLUMNS] for r in csv.DictReader(f)]
    if not rows:
        raise SystemExit(f"{run_dir}/tracking.csv has no rows")
    t0 = rows[0][0]
    after = [r for r in rows if r[0] > t0 + AFTER_FIRST_ROW_S]
    if not after:
        raise SystemExit(f"{run_dir}/tracking.csv has no rows after the ramp-in")
    return after
