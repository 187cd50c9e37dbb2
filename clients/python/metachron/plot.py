"""The paper's figures from a run folder (docs/results.md has the files they read).

    python3 -m metachron.plot RUN_DIR [--out DIR]        (or: metachron plot RUN_DIR)

RUN_DIR is what `metachron run --out` or `metachron results --out` wrote (tips.csv, centroid.csv,
friction.csv, summary.json, spec.json); a run still going (no summary.json yet, or one with
"complete": false) is drawn from its frames so far, the titles and plots.json saying so. Writes, as PNG and SVG, into DIR (default RUN_DIR/plots):

  tip_paths    every cilium's tip in the x-z plane over the last whole field cycle (Fig. 2, 7a),
               coloured by the field's angle, with the field direction drawn at eight instants;
  tip_x        tip x against time per cilium (Fig. 7a's bands) and the centroid's x against time
               with the field cycles marked (Fig. 7b);
  friction     the x floor force per cilium (rows) over time (columns) as a diverging map
               (Fig. 6b), and the floor contact nodes per cilium over time;

and plots.json: the data each figure draws, as plotted (for checks and for replotting elsewhere).
A run without a floor (no friction rows) gets no friction figure.

    python3 -m metachron.plot RESULTS_DIR [--out DIR]

RESULTS_DIR holds paper_checks.json and runs/ (the repository's results/): the paper's figures,
ours beside theirs (metachron/paper_figures.py).

    python3 -m metachron.plot STUDY_DIR [--out DIR]

STUDY_DIR is a folder of run folders (a sweep, `paper_checks crawl --out DIR`): one figure,
study_crawl, of the crawl per field cycle (summary.json's displacement_per_cycle_mm) against the
magnetization's wave vector, one point per preset and field period with the seeds' standard
deviation as error bars (Fig. 5b); runs that are not complete are left out and listed. Uses Debian's
python3-matplotlib (Agg backend) and python3-numpy; nothing else.
"""
import argparse
import csv
import json
import math
import os
import sys


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    # A run that is still writing may have left its last line half written: not a frame yet.
    if rows and (None in rows[-1].values() or any(v == "" for v in rows[-1].values())):
        rows.pop()
    return rows


class RunData:
    """A run folder's frames, per cilium; lengths in mm, time in s, forces in mN."""

    def __init__(self, run_dir):
        self.dir = run_dir
        for name in ("tips.csv", "centroid.csv"):
            if not os.path.isfile(os.path.join(run_dir, name)):
                raise FileNotFoundError(
                    f"{run_dir}: no {name} (a run folder from `metachron run --out DIR` or `metachron results`)")
        # A run still going (or stopped) has no summary.json yet, or one that says it is not
        # complete: its frames so far are drawn, and the figures say so.
        self.summary = {}
        if os.path.isfile(os.path.join(run_dir, "summary.json")):
            with open(os.path.join(run_dir, "summary.json")) as f:
                self.summary = json.load(f)
        self.complete = bool(self.summary.get("complete"))
        spec_path = os.path.join(run_dir, "spec.json")
        self.spec = {}
        if os.path.isfile(spec_path):
            with open(spec_path) as f:
                self.spec = json.load(f)
        self.centroid = _read_csv(os.path.join(run_dir, "centroid.csv"))
        if not self.centroid:
            raise ValueError(f"{run_dir}/centroid.csv has no frames")
        self.times = [float(r["time_s"]) for r in self.centroid]
        self.field_angle = [float(r["field_angle_deg"]) for r in self.centroid]
        self.centroid_x = [1e3 * float(r["x_m"]) for r in self.centroid]
        self.tips = {}  # cilium -> {"t": [...], "x": [...], "z": [...]}
        for r in _read_csv(os.path.join(run_dir, "tips.csv")):
            c = self.tips.setdefault(int(r["cilium"]), {"t": [], "x": [], "z": []})
            c["t"].append(float(r["time_s"]))
            c["x"].append(1e3 * float(r["x_m"]))
            c["z"].append(1e3 * float(r["z_m"]))
        self.friction = {}  # cilium -> {"t", "fx", "contact"}; 0 is the substrate
        # fx: the interval mean where the file has it (docs/results.md: under noise the force at
        # the frame's step is that step's kicks), else the force at the frame's step.
        self.friction_is_interval_mean = False
        fpath = os.path.join(run_dir, "friction.csv")
        if os.path.isfile(fpath):
            rows = _read_csv(fpath)
            self.friction_is_interval_mean = bool(rows) and "fx_mean_n" in rows[0]
            key = "fx_mean_n" if self.friction_is_interval_mean else "fx_n"
            for r in rows:
                c = self.friction.setdefault(int(r["cilium"]), {"t": [], "fx": [], "contact": []})
                c["t"].append(float(r["time_s"]))
                c["fx"].append(1e3 * float(r[key]))
                c["contact"].append(int(r["contact_nodes"]))
        field = self.spec.get("field", {})
        rate = float(field.get("rotationRateDegPerS", field.get("rotation_rate_deg_per_s", 0)) or 0)
        self.period_s = 360.0 / abs(rate) if rate else None
        self.field_start_s = float(field.get("startTimeS", field.get("start_time_s", 0)) or 0)

    def cycle_bounds(self):
        """Start times of the whole field cycles within the run."""
        if not self.period_s:
            return []
        end = self.times[-1]
        k, out = 0, []
        while self.field_start_s + k * self.period_s <= end + 1e-9:
            out.append(self.field_start_s + k * self.period_s)
            k += 1
        return out

    def last_cycle(self):
        """(t0, t1) of the last whole field cycle, or the whole run when it has none."""
        b = self.cycle_bounds()
        if len(b) >= 2:
            return b[-2], b[-1], True
        return self.times[0], self.times[-1], False


def _partial(run):
    return "" if run.complete else f"\n[run not complete: frames to {run.times[-1]:.4g} s]"


def _wrap(deg):
    """An angle in [-180, 180)."""
    return (deg + 180.0) % 360.0 - 180.0


def _select(ts, t0, t1):
    return [i for i, t in enumerate(ts) if t0 - 1e-9 <= t <= t1 + 1e-9]


def save_figure(fig, out_dir, name, written):
    """NAME.png and NAME.svg in out_dir, their paths appended to `written` (the figures' one style)."""
    import matplotlib

    matplotlib.rcParams["svg.hashsalt"] = "metachron"  # the same SVG from the same data
    for ext in ("png", "svg"):
        path = os.path.join(out_dir, f"{name}.{ext}")
        fig.savefig(path, dpi=120, metadata={"Date": None} if ext == "svg" else None)
        written.append(path)


def plot_tip_paths(run, plt, out_dir, written, data):
    t0, t1, whole = run.last_cycle()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    entry = {"t0_s": t0, "t1_s": t1, "whole_cycle": whole, "cilia": {}}
    idx = _select(run.times, t0, t1)
    angles = [_wrap(run.field_angle[i]) for i in idx]  # centroid.csv's angle keeps counting turns
    sc = None
    for c, tip in sorted(run.tips.items()):
        sel = _select(tip["t"], t0, t1)
        xs = [tip["x"][i] for i in sel]
        zs = [tip["z"][i] for i in sel]
        ax.plot(xs, zs, color="0.6", lw=0.8)
        if len(sel) == len(angles):
            sc = ax.scatter(xs, zs, c=angles, cmap="hsv", s=6, vmin=-180, vmax=180)
        entry["cilia"][str(c)] = {"x_mm": xs, "z_mm": zs}
    # The field's direction at eight instants of the window, as a compass in a corner.
    if idx:
        compass = ax.inset_axes([0.86, 0.72, 0.13, 0.26])
        compass.set_xlim(-1.2, 1.2)
        compass.set_ylim(-1.2, 1.2)
        compass.set_aspect("equal")
        compass.set_xticks([])
        compass.set_yticks([])
        compass.set_title("B", fontsize=8)
        marks = [idx[int(k * (len(idx) - 1) / 7)] for k in range(8)] if len(idx) > 1 else idx
        for i in marks:
            a = math.radians(run.field_angle[i])
            compass.annotate("", xy=(math.cos(a), math.sin(a)), xytext=(0, 0),
                             arrowprops={"arrowstyle": "->", "color": plt.cm.hsv((_wrap(run.field_angle[i]) + 180) / 360)})
        entry["field_marks_deg"] = [run.field_angle[i] for i in marks]
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="field angle (deg, from +x toward +z)")
    ax.set_xlabel("tip x (mm)")
    ax.set_ylabel("tip z (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    what = "last field cycle" if whole else "whole run (under one field cycle)"
    ax.set_title(f"Tip paths, {what}: {t0:.3g}-{t1:.3g} s" + _partial(run))
    fig.tight_layout()
    save_figure(fig, out_dir, "tip_paths", written)
    plt.close(fig)
    data["tip_paths"] = entry


def plot_tip_x(run, plt, out_dir, written, data):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    entry = {"cilia": {}, "centroid": {"t_s": run.times, "x_mm": run.centroid_x}, "cycle_starts_s": run.cycle_bounds()}
    for c, tip in sorted(run.tips.items()):
        a1.plot(tip["t"], tip["x"], lw=0.9, label=f"{c}")
        entry["cilia"][str(c)] = {"t_s": tip["t"], "x_mm": tip["x"]}
    a1.set_ylabel("tip x (mm)")
    if len(run.tips) <= 10:
        a1.legend(title="cilium", fontsize=7, ncol=5)
    a2.plot(run.times, run.centroid_x, color="k")
    for b in run.cycle_bounds():
        for a in (a1, a2):
            a.axvline(b, color="0.7", lw=0.7, ls="--")
    a2.set_ylabel("centroid x (mm)")
    a2.set_xlabel("time (s)")
    a1.set_title("Tip x per cilium; centroid x (dashed: field cycle starts)" + _partial(run))
    fig.tight_layout()
    save_figure(fig, out_dir, "tip_x", written)
    plt.close(fig)
    data["tip_x"] = entry


def plot_friction(run, plt, np, out_dir, written, data):
    cilia = sorted(c for c in run.friction if c > 0)
    if not cilia or not any(any(run.friction[c]["contact"]) for c in run.friction):
        return
    n = min(len(run.friction[c]["t"]) for c in cilia)  # a run still writing: its whole frames only
    t = run.friction[cilia[0]]["t"][:n]
    fx = np.array([run.friction[c]["fx"][:n] for c in cilia])
    contact = np.array([run.friction[c]["contact"][:n] for c in cilia])
    lim = float(np.max(np.abs(fx))) or 1.0
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    extent = [t[0], t[-1], cilia[0] - 0.5, cilia[-1] + 0.5]
    im = a1.imshow(fx, aspect="auto", origin="lower", cmap="RdBu_r", vmin=-lim, vmax=lim, extent=extent,
                   interpolation="nearest")
    fig.colorbar(im, ax=a1, label="floor force x (mN)")
    a1.set_ylabel("cilium")
    over = ", mean over each frame interval" if run.friction_is_interval_mean else ", at each frame's step"
    a1.set_title("Floor force x per cilium (friction" + over + "; substrate row left out)" + _partial(run))
    im2 = a2.imshow(contact, aspect="auto", origin="lower", cmap="viridis", extent=extent, interpolation="nearest")
    fig.colorbar(im2, ax=a2, label="floor contact nodes")
    a2.set_ylabel("cilium")
    a2.set_xlabel("time (s)")
    if len(cilia) <= 25:
        for a in (a1, a2):
            a.set_yticks(cilia)
    fig.tight_layout()
    save_figure(fig, out_dir, "friction", written)
    plt.close(fig)
    data["friction"] = {"t_s": t, "cilia": cilia, "fx_mn": fx.tolist(), "contact_nodes": contact.tolist(),
                        "color_limit_mn": lim, "interval_mean": run.friction_is_interval_mean}


def _wave_vector(spec):
    """The magnetization's wave vector (rad/m): 0 for a uniform one, None for a per-cilium list."""
    mag = spec.get("magnetization", {})
    if "wave" in mag:
        return float(mag["wave"].get("wave_vector_rad_per_m", 0) or 0)
    if "uniform_angle_deg" in mag:
        return 0.0
    return None


# Spec paths that say how a run was made, not what was simulated: runs that differ only in these
# are replicas of one point.
_NOT_PARAMETERS = ("solver.seed", "solver.threads", "solver.replicas", "display_name")


def _flat_spec(spec, prefix=""):
    """A spec as {path: value as JSON}, leaves only; a data file by its file name (a study made on
    two machines names the same deck by two absolute paths)."""
    out = {}
    for key, value in spec.items():
        path = prefix + key
        if isinstance(value, dict):
            out.update(_flat_spec(value, path + "."))
        elif path.startswith("output.") or path in _NOT_PARAMETERS:
            continue
        else:
            if path == "geometry.lammps_data.path" and isinstance(value, str):
                value = os.path.basename(value)
            out[path] = json.dumps(value, sort_keys=True)
    return out


def study_runs(study_dir):
    """The run folders of a study (one level down, with a summary.json): (runs, left_out). Each run
    carries its spec's parameters (`_flat_spec`)."""
    runs, left_out = [], []
    for name in sorted(os.listdir(study_dir)):
        d = os.path.join(study_dir, name)
        if not os.path.isfile(os.path.join(d, "summary.json")):
            if os.path.isfile(os.path.join(d, "tips.csv")):  # a run folder without its summary yet
                left_out.append({"run": name, "why": "no summary.json (still running, or stopped early)"})
            continue
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        spec = {}
        if os.path.isfile(os.path.join(d, "spec.json")):
            with open(os.path.join(d, "spec.json")) as f:
                spec = json.load(f)
        why = None
        k = _wave_vector(spec)
        per_cycle = summary.get("displacement_per_cycle_mm")
        if not summary.get("complete"):
            why = "not complete"
        elif per_cycle is None:
            why = "no whole field cycle"
        elif k is None:
            why = "no wave vector (per-cilium angles)"
        if why:
            left_out.append({"run": name, "why": why})
            continue
        rate = float(spec.get("field", {}).get("rotation_rate_deg_per_s", 0) or 0)
        runs.append({"run": name, "preset": spec.get("preset") or name, "wave_vector_rad_per_m": k,
                     "period_s": round(360.0 / abs(rate), 4) if rate else None,
                     "seed": str(spec.get("solver", {}).get("seed", "")), "crawl_mm_per_cycle": float(per_cycle),
                     "_parameters": _flat_spec(spec)})
    return runs, left_out


def group_runs(runs):
    """Runs grouped by every spec parameter that differs between any two of them (the seed, the
    threads and the output aside): [(parameters, runs)], each group's parameters as
    {path: value} over those paths. The magnetization and the preset name are what the x axis
    and the labels show; the other differing paths name the group in the legend."""
    paths = sorted({p for r in runs for p in r["_parameters"]})
    differing = [p for p in paths if len({r["_parameters"].get(p) for r in runs}) > 1]
    groups = {}
    for r in runs:
        key = tuple(r["_parameters"].get(p) for p in differing)
        groups.setdefault(key, []).append(r)
    out = []
    for key, rs in groups.items():
        out.append(({p: (json.loads(v) if v is not None else None) for p, v in zip(differing, key)}, rs))
    return out


def _series_label(parameters):
    """The legend entry of a group: its differing parameters other than the magnetization and the
    preset's name (those are the x axis and the point's label)."""
    shown = {p: v for p, v in parameters.items()
             if not p.startswith("magnetization.") and p != "preset"}
    return ", ".join(f"{p.split('.')[-1]}={'default' if v is None else v}" for p, v in sorted(shown.items())) \
        or "all runs alike"


def plot_study(study_dir, out_dir=None):
    """Crawl per cycle against the wave vector over a study's runs, one point per group of runs
    that differ only in their seed (`group_runs`); returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs, left_out = study_runs(study_dir)
    if not runs:
        raise ValueError(f"{study_dir}: no complete run folders with a whole field cycle"
                         + (f" (left out: {left_out})" if left_out else ""))
    points = []
    for parameters, rs in group_runs(runs):
        v = [r["crawl_mm_per_cycle"] for r in rs]
        n = len(v)
        mean = sum(v) / n
        sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1)) if n > 1 else None
        points.append({"preset": rs[0]["preset"], "period_s": rs[0]["period_s"],
                       "wave_vector_rad_per_m": rs[0]["wave_vector_rad_per_m"], "parameters": parameters,
                       "series": _series_label(parameters), "n": n, "seeds": [r["seed"] for r in rs],
                       "mean_mm": mean, "sd_mm": sd, "runs": [r["run"] for r in rs]})
    points.sort(key=lambda p: (p["series"], p["wave_vector_rad_per_m"], p["preset"]))
    for r in runs:
        del r["_parameters"]
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.scatter([r["wave_vector_rad_per_m"] for r in runs], [r["crawl_mm_per_cycle"] for r in runs], s=8,
               color="0.55", zorder=1, label="single runs")
    for series in sorted({p["series"] for p in points}):
        ps = [p for p in points if p["series"] == series]
        ax.errorbar([p["wave_vector_rad_per_m"] for p in ps], [p["mean_mm"] for p in ps],
                    yerr=[p["sd_mm"] or 0 for p in ps], fmt="o", capsize=4, label=series)
        for p in ps:
            ax.annotate(f"{p['preset']} (n={p['n']})", (p["wave_vector_rad_per_m"], p["mean_mm"]),
                        textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("magnetization wave vector k (rad/m; phase step k d per cilium)")
    ax.set_ylabel("crawl per field cycle (mm)")
    ax.set_title("Crawl per cycle against the wave vector (error bars: sd over seeds)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out_dir = out_dir or os.path.join(study_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    written = []
    save_figure(fig, out_dir, "study_crawl", written)
    plt.close(fig)
    path = os.path.join(out_dir, "plots.json")
    with open(path, "w") as f:
        json.dump({"study_dir": os.path.abspath(study_dir),
                   "study_crawl": {"points": points, "runs": runs, "left_out": left_out}}, f)
    written.append(path)
    return written


def plot_run(run_dir, out_dir=None):
    """Draws every figure of a run folder; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    run = RunData(run_dir)
    out_dir = out_dir or os.path.join(run_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    written, data = [], {"run_dir": os.path.abspath(run_dir), "complete": run.complete}
    plot_tip_paths(run, plt, out_dir, written, data)
    plot_tip_x(run, plt, out_dir, written, data)
    plot_friction(run, plt, np, out_dir, written, data)
    path = os.path.join(out_dir, "plots.json")
    with open(path, "w") as f:
        json.dump(data, f)
    written.append(path)
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(prog="metachron plot", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", help="a run folder (metachron run --out DIR) or a study folder of run folders")
    ap.add_argument("--out", help="folder for the figures (default RUN_DIR/plots)")
    args = ap.parse_args(argv)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("metachron plot: needs Debian's python3-matplotlib (scripts/setup.sh installs it)", file=sys.stderr)
        return 1
    try:
        is_run = os.path.isfile(os.path.join(args.run_dir, "tips.csv"))
        from metachron import paper_figures

        if paper_figures.is_results_dir(args.run_dir):
            written = paper_figures.plot_results(args.run_dir, args.out)
        elif not is_run and os.path.isdir(args.run_dir) and study_runs(args.run_dir) != ([], []):
            written = plot_study(args.run_dir, args.out)
        elif not is_run and os.path.isdir(args.run_dir):
            raise FileNotFoundError(f"{args.run_dir}: no tips.csv and no run folders in it: neither a run folder "
                                    "(metachron run --out DIR) nor a study of them (paper_checks crawl --out DIR)")
        else:
            written = plot_run(args.run_dir, args.out)
    except (FileNotFoundError, ValueError, KeyError) as e:
        print(f"metachron plot: {e}", file=sys.stderr)
        return 2
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
