#!/usr/bin/env python3
"""How a robot follows a dragged magnet: one row per run folder (docs/fields.md, "Demonstrations").

    scripts/magnet_drag.py RUN [RUN ...] [--source N]
    scripts/magnet_drag.py --page     # writes docs/fields.md's two drag tables from results/runs
    scripts/magnet_drag.py --check    # exit 1 when the page is not what the runs give

Reads each folder's spec.json (the source's centre and its program, piecewise linear) and
centroid.csv, and prints, at the end of the tow (the moving segment, or the run's last frame
if earlier), the tow speed, the magnet's and the robot's travel, the lag (magnet x minus the robot's x: its
centroid and its front tip, from tips.csv when the folder has it), the robot's speed over the
tow's last second, and whether it follows: "yes"
where its speed over that second is within 20 % of the magnet's or it is closing on the magnet,
"lost" where it falls behind faster than that.
"""
import argparse
import csv
import json
import pathlib
import sys

from page_table import put


def source_centre(source):
    for kind in ("block_magnet", "dipole"):
        if kind in source:
            c = source[kind].get("center_m") or source[kind].get("position_m") or {}
            return [c.get(k, 0.0) for k in "xyz"]
    raise SystemExit("the source is neither a block magnet nor a dipole")


def magnet_path(source):
    """[(t, x)] corners of the source centre's x over its program's segments."""
    t, x = 0.0, source_centre(source)[0]
    path = [(t, x)]
    for seg in source.get("program", {}).get("segments", []):
        t += seg.get("duration_s", 0.0)
        if "move_to_m" in seg:
            x = seg["move_to_m"].get("x", 0.0)
        path.append((t, x))
    return path


def at(path, t):
    for (t0, x0), (t1, x1) in zip(path, path[1:]):
        if t0 <= t <= t1:
            return x0 if t1 == t0 else x0 + (x1 - x0) * (t - t0) / (t1 - t0)
    return path[-1][1]


def tow_window(path):
    """The moving segment: (start, end, speed) of the first segment whose x changes."""
    for (t0, x0), (t1, x1) in zip(path, path[1:]):
        if x1 != x0 and t1 > t0:
            return t0, t1, (x1 - x0) / (t1 - t0)
    raise SystemExit("the source's program does not move it along x")


def read_series(path, column):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [(float(r["time_s"]), float(r[column])) for r in rows]


def front_tips(run):
    tips = run / "tips.csv"
    if not tips.exists():
        return None
    front = {}
    with open(tips) as f:
        for r in csv.DictReader(f):
            t = float(r["time_s"])
            front[t] = max(front.get(t, -1e9), float(r["x_m"]))
    return sorted(front.items())


def value_at(series, t):
    return min(series, key=lambda p: abs(p[0] - t))[1]


def row(run, source_index):
    spec = json.loads((run / "spec.json").read_text())
    source = spec["field"]["sources"][source_index]
    path = magnet_path(source)
    _, end, speed = tow_window(path)
    centroid = read_series(run / "centroid.csv", "x_m")
    t_end = min(end, centroid[-1][0])
    robot_speed = (value_at(centroid, t_end) - value_at(centroid, t_end - 1.0)) / 1.0
    lag = at(path, t_end) - value_at(centroid, t_end)
    lag_before = at(path, t_end - 1.0) - value_at(centroid, t_end - 1.0)
    closing = lag <= lag_before
    follows = "yes" if closing or robot_speed >= 0.8 * speed else "lost"
    front = front_tips(run)
    front_lag = f"{(at(path, t_end) - value_at(front, t_end)) * 1e3:+.1f}" if front else "—"
    return speed, (f"| {speed * 1e3:g} | {(at(path, t_end) - path[0][1]) * 1e3:.1f} | "
                   f"{(value_at(centroid, t_end) - centroid[0][1]) * 1e3:+.3f} | {lag * 1e3:.1f} | {front_lag} | "
                   f"{round(robot_speed * 1e3, 2) + 0.0:.2f} | {follows} | `{run.name}` |")


def table(runs, source=0):
    rows = []
    for run in runs:
        if not (run / "spec.json").exists() or not (run / "centroid.csv").exists():
            sys.exit(f"{run}: not a run folder (needs spec.json and centroid.csv)")
        rows.append(row(run, source))
    head = ["| V, mm/s | magnet travel, mm | robot travel, mm | lag of the centroid, mm | "
            "lag of the front tip, mm | robot speed over the tow's last second, mm/s | follows? | run |",
            "|---|---|---|---|---|---|---|---|"]
    return "\n".join(head + [line for _, line in sorted(rows, key=lambda r: r[0])])


ROOT = pathlib.Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "fields.md"
# (marker name, the committed runs it is made of)
TABLES = (("magnet-drag-table", "magnet-drag-design-reduced-v*"), ("magnet-tow-table", "magnet-tow-design-v*"))


def page():
    text = PAGE.read_text()
    for name, pattern in TABLES:
        runs = sorted((ROOT / "results" / "runs").glob(pattern))
        if not runs:
            sys.exit(f"magnet_drag.py: no runs results/runs/{pattern}")
        text = put(text, f"<!-- {name}: begin (scripts/magnet_drag.py) -->", f"<!-- {name}: end -->",
                   table(runs), PAGE)
    return text


def main():
    if sys.argv[1:] in (["--page"], ["--check"]):
        new = page()
        if sys.argv[1] == "--page":
            PAGE.write_text(new)
        elif new != PAGE.read_text():
            sys.exit("docs/fields.md's drag tables are not what results/runs gives: run scripts/magnet_drag.py --page")
        return
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=pathlib.Path)
    ap.add_argument("--source", type=int, default=0, help="index in field.sources (default 0)")
    a = ap.parse_args()
    print(table(a.runs, a.source))


if __name__ == "__main__":
    main()
