"""The paper's comparisons as figures, drawn from a results folder of committed data.

    python3 -m metachron.plot RESULTS_DIR --out docs/figures     (or: metachron plot results --out docs/figures)

RESULTS_DIR holds paper_checks.json (one value per run of each check, docs/paper.md's data) and
runs/NAME/ (the run folders' small files: summary.json, spec.json, centroid.csv, and for some
tips.csv and friction.csv). Writes, as PNG and SVG:

  fig2_single_cilia     the tip path of a clamped cilium over its second field cycle for each
                        magnetization angle (runs/single-cilium-*), coloured by the field angle;
  fig4_rolling          the rolling deck's centroid x against time at each load (runs/rolling-*),
                        and its body rotation per cycle against the load (paper_checks.json);
  fig5a_10d_pair        anti-10d against sym-10d, the crawl of each seed's first cycle and the
                        groups' 95 % intervals (paper_checks.json);
  fig5b_crawl_by_pattern  the crawl per cycle of each magnetization pattern, every seed and the
                        mean +- SE, the paper's ~2.5 mm per cycle for anti-6d marked;
  fig6b_7/              the 4-cycle anti-6d run's own figures (tip_paths, tip_x: Fig. 7's bands
                        and centroid; friction: Fig. 6b's map), as `metachron plot RUN_DIR` draws them;

and figures.json: what each figure drew, from which files.
"""
import glob
import json
import os

from metachron import plot as run_plots
from metachron.stats import stats

PAPER_ANTI_6D_MM_PER_CYCLE = 2.5  # the paper's Fig. 5b, "about 2.5 mm per cycle"
PATTERNS = ["crawl-anti-0d", "crawl-anti-6d", "crawl-anti-10d", "crawl-anti-20d",
            "crawl-sym-6d", "crawl-sym-10d", "crawl-sym-20d"]


def is_results_dir(path):
    return os.path.isfile(os.path.join(path, "paper_checks.json"))


def _check(checks, check_id):
    for c in checks["checks"]:
        if c["id"] == check_id:
            return c
    raise KeyError(f"paper_checks.json has no check '{check_id}'")


def _load_pa(spec):
    m = spec.get("magnetization", {})
    f = spec.get("field", {})
    return float(m.get("magnitude_a_per_m", 0)) * float(f.get("magnitude_t", 0))


def fig2_single_cilia(results, plt, out, written, data):
    runs = sorted((run_plots.RunData(d) for d in glob.glob(os.path.join(results, "runs", "single-cilium-*"))),
                  key=lambda run: float(run.spec["magnetization"].get("uniform_angle_deg", 0)))
    if not runs:
        return
    cols = 2
    rows = (len(runs) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(9, 2.0 * rows + 1.2), squeeze=False)
    entry = []
    for ax, run in zip(axes.flat, runs):
        t0, t1, _ = run.last_cycle()
        tip = run.tips[min(run.tips)]
        idx = run_plots._select(tip["t"], t0, t1)
        angles = [run_plots._wrap(run.field_angle[i]) for i in idx]
        sc = ax.scatter([tip["x"][i] for i in idx], [tip["z"][i] for i in idx], c=angles, cmap="hsv",
                        vmin=-180, vmax=180, s=6)
        ax.plot([tip["x"][i] for i in idx], [tip["z"][i] for i in idx], color="0.6", lw=0.5, zorder=0)
        angle = run.spec["magnetization"].get("uniform_angle_deg", 0)
        ax.set_title(f"magnetization {angle:g} deg")
        ax.set_xlabel("tip x (mm)")
        ax.set_aspect("equal")
        entry.append({"run": os.path.relpath(run.dir, results), "angle_deg": angle, "cycle_s": [t0, t1]})
    for row in axes:
        row[0].set_ylabel("tip z (mm)")
    fig.colorbar(sc, ax=axes.ravel().tolist(), label="field angle (deg)", shrink=0.8)
    fig.suptitle("Fig. 2: a clamped cilium's tip over its second 12-s field cycle (implicit, no noise)", y=0.99)
    run_plots.save_figure(fig, out, "fig2_single_cilia", written)
    plt.close(fig)
    data["fig2_single_cilia"] = entry


def fig4_rolling(results, checks, plt, out, written, data):
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    runs = []
    for d in glob.glob(os.path.join(results, "runs", "rolling-*")):
        with open(os.path.join(d, "spec.json")) as f:
            runs.append((d, json.load(f)))
    runs.sort(key=lambda r: _load_pa(r[1]))
    cmap = plt.cm.viridis
    entry = {"runs": [], "rotation_per_cycle_deg": {}}
    for d, spec in runs:
        rows = run_plots._read_csv(os.path.join(d, "centroid.csv"))
        load = _load_pa(spec)
        seed = spec.get("solver", {}).get("seed", "?")
        x0 = float(rows[0]["x_m"])
        left.plot([float(r["time_s"]) for r in rows], [1e3 * (float(r["x_m"]) - x0) for r in rows],
                  color=cmap((load - 700) / 800), lw=1.2, label=f"M·B {load:.0f} Pa, seed {seed}")
        entry["runs"].append({"run": os.path.relpath(d, results), "load_pa": load, "seed": seed})
    left.set_xlabel("time (s)")
    left.set_ylabel("centroid x from its start (mm)")
    left.set_title("centroid of the rolling deck, the deck's noise, 12-s period")
    left.legend(fontsize=7)
    loads = {}
    for g, runs_ in _check(checks, "rolling-threshold")["groups"].items():
        loads.setdefault(float(g), []).extend(runs_.values())
    cycles = {}
    for v in _check(checks, "rolling")["groups"]["rolling"].values():
        cycles.setdefault(1440.0, []).append(v / 2)  # two cycles per run there
    for load, vals in sorted({**loads, **{k: loads.get(k, []) + v for k, v in cycles.items()}}.items()):
        right.scatter([load] * len(vals), vals, color="k", s=14, zorder=3)
        entry["rotation_per_cycle_deg"][f"{load:g}"] = vals
    right.axhline(-90, color="0.5", ls=":", lw=1)
    right.axhline(90, color="0.5", ls=":", lw=1, label="a quarter turn (rolled)")
    right.axvline(1080, color="tab:red", ls="--", lw=1, label="the paper's threshold, 60 mT (1080 Pa)")
    right.set_xlabel("load M·B (Pa)")
    right.set_ylabel("body rotation per field cycle (deg)")
    right.set_title("does it roll? every seed at each load")
    right.legend(fontsize=7)
    fig.suptitle("Fig. 4 and the 60-mT threshold: metachron at the paper's conditions")
    fig.tight_layout()
    run_plots.save_figure(fig, out, "fig4_rolling", written)
    plt.close(fig)
    data["fig4_rolling"] = entry


def fig5a_10d_pair(checks, plt, out, written, data):
    c = _check(checks, "fig5a-10d-pair")
    fig, ax = plt.subplots(figsize=(5, 4))
    entry = {}
    for i, name in enumerate((c["criterion"]["positive"], c["criterion"]["negative"])):
        vals = list(c["groups"][name].values())
        mean, se, n, (lo, hi) = stats(vals)
        half = (hi - lo) / 2
        ax.scatter([i] * n, vals, color="0.4", s=14, zorder=3)
        ax.errorbar([i + 0.15], [mean], yerr=[half], fmt="o", color="tab:blue", capsize=4)
        entry[name] = {"values": vals, "mean": mean, "se": se, "ci95_half": half}
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks([0, 1], [c["criterion"]["positive"], c["criterion"]["negative"]])
    ax.set_xlim(-0.5, 1.5)
    ax.set_ylabel("crawl per field cycle (mm)")
    ax.set_title("Fig. 5a: opposite directions? (first cycle;\neach seed, mean with its 95 % interval)", fontsize=10)
    fig.tight_layout()
    run_plots.save_figure(fig, out, "fig5a_10d_pair", written)
    plt.close(fig)
    data["fig5a_10d_pair"] = entry


def fig5b_crawl_by_pattern(checks, plt, out, written, data):
    groups = _check(checks, "fig5b-fastest")["groups"]
    fig, ax = plt.subplots(figsize=(8, 4))
    entry = {}
    names = [p for p in PATTERNS if p in groups]
    for i, name in enumerate(names):
        vals = list(groups[name].values())
        mean, se, n, _ = stats(vals)
        ax.scatter([i] * n, vals, color="0.45", s=14, zorder=3)
        ax.errorbar([i + 0.18], [mean], yerr=[0 if se != se else se], fmt="o",
                    color="tab:blue" if "anti" in name else "tab:orange", capsize=4)
        ax.annotate(f"n={n}", (i, min(vals)), textcoords="offset points", xytext=(0, -14), ha="center", fontsize=7)
        entry[name] = {"values": vals, "mean": mean, "se": se}
    if "crawl-anti-6d" in names:
        i = names.index("crawl-anti-6d")
        ax.scatter([i], [PAPER_ANTI_6D_MM_PER_CYCLE], marker="*", s=150, color="tab:red", zorder=4,
                   label="the paper: about 2.5 mm per cycle")
        ax.legend(fontsize=8, loc="lower left")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(range(len(names)), [n.replace("crawl-", "") for n in names])
    ax.set_ylabel("crawl per field cycle (mm)")
    ax.set_title("Fig. 5b: crawl of each magnetization pattern, first cycle after landing\n"
                 "(the decks' noise, 12-s period; each seed, mean +- SE)", fontsize=10)
    fig.tight_layout()
    run_plots.save_figure(fig, out, "fig5b_crawl_by_pattern", written)
    plt.close(fig)
    data["fig5b_crawl_by_pattern"] = entry


def plot_results(results, out_dir=None):
    """Draws every paper figure from a results folder; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = out_dir or os.path.join(results, "figures")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(results, "paper_checks.json")) as f:
        checks = json.load(f)
    written, data = [], {"results_dir": os.path.basename(os.path.abspath(results))}
    fig2_single_cilia(results, plt, out, written, data)
    fig4_rolling(results, checks, plt, out, written, data)
    fig5a_10d_pair(checks, plt, out, written, data)
    fig5b_crawl_by_pattern(checks, plt, out, written, data)
    four = sorted(glob.glob(os.path.join(results, "runs", "crawl-anti-6d-*-4cycles")))
    if four:
        sub = os.path.join(out, "fig6b_7")
        written += run_plots.plot_run(four[0], sub)
        data["fig6b_7"] = os.path.relpath(four[0], results)
        with open(os.path.join(sub, "plots.json")) as f:
            drawn = json.load(f)
        drawn["run_dir"] = data["fig6b_7"]  # relative to the results folder, not this machine's path
        with open(os.path.join(sub, "plots.json"), "w") as f:
            json.dump(drawn, f)
    path = os.path.join(out, "figures.json")
    with open(path, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True)
    written.append(path)
    return written
