#!/usr/bin/env python3
"""The design mode against the faithful mode, from committed runs: one row per design-mode run in
results/runs/design-mode/ (its summary.json, spec.json, centroid.csv and design_run.json), beside
the faithful mode's seed mean of the same preset from results/paper_checks.json (Fig. 5b's first
cycles). The table goes into docs/validation.md between its two markers.

    scripts/design_table.py                      # rewrites the table in docs/validation.md
    scripts/design_table.py --check              # exit 1 when the page is not what the runs give
    scripts/design_table.py collect RUN NAME PRESET   # copies a finished run in as NAME
"""
import collections
import csv
import json
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, os.path.join(ROOT, "clients", "python"))
from metachron.stats import stats  # noqa: E402
from page_table import put  # noqa: E402
RUNS = os.path.join(ROOT, "results", "runs", "design-mode")
CHECKS = os.path.join(ROOT, "results", "paper_checks.json")
PAGE = os.path.join(ROOT, "docs", "validation.md")
BEGIN, END = "<!-- design-table: begin (scripts/design_table.py) -->", "<!-- design-table: end -->"
MODE_BEGIN, MODE_END = "<!-- design-mode-table: begin (scripts/design_table.py) -->", "<!-- design-mode-table: end -->"
HALVES_BEGIN, HALVES_END = "<!-- design-halves-table: begin (scripts/design_table.py) -->", "<!-- design-halves-table: end -->"
WAVE_BEGIN, WAVE_END = "<!-- design-wave-table: begin (scripts/design_table.py) -->", "<!-- design-wave-table: end -->"
FAITHFUL_RUNS = os.path.join(ROOT, "results", "runs")
MODE_HEADER = os.path.join(ROOT, "spec", "design_mode.h")
CALIBRATED_ON = "crawl-anti-6d"  # the preset whose faithful mean the mode's slip speed was fitted to
FIELD_START_S = 0.3  # the decks' landing; a cilium counts as on the floor in a frame from then on


def fmt(x):
    return f"{x:+.3f}".replace("-", "−")


def mode_wall():
    """The design mode's wall constants as spec/design_mode.h states them: (gamma, zone, eps_v)."""
    text = open(MODE_HEADER).read()
    value = {}
    for name in ("kCohesionJPerM2", "kZoneLengthM", "kSlipVelocityMPerS"):
        m = re.search(name + r" = ([0-9.eE+-]+);", text)
        if not m:
            sys.exit(f"design_table.py: {MODE_HEADER} has no '{name} = ...;'")
        value[name] = float(m.group(1))
    return value["kCohesionJPerM2"], value["kZoneLengthM"], value["kSlipVelocityMPerS"]


def wall_as_run(spec):
    """The floor a run had: a solver.mode DESIGN spec.json keeps the wall as written, which the mode
    replaced by its own where it was not already a cohesive zone / mollified friction
    (spec/design_mode.cpp, docs/solvers.md "The design mode")."""
    w = dict(spec["contact"]["wall"])
    if spec.get("solver", {}).get("mode") != "DESIGN":
        return w
    gamma, zone, eps = mode_wall()
    if w.get("normal_model") != "COHESIVE_ZONE":
        w.update(normal_model="COHESIVE_ZONE", cohesion_j_per_m2=gamma, cohesive_zone_length_m=zone)
    if w.get("tangential_model") != "MOLLIFIED_COULOMB":
        w.update(tangential_model="MOLLIFIED_COULOMB", slip_velocity_m_per_s=eps)
    w["tangential_damping_ratio"] = 0
    return w


def mesh_text(spec):
    """The body's mesh: the decks' data file, or the native mesh at its element size."""
    g = spec.get("geometry", {})
    if "lammps_data" in g:
        return ""
    return f", native {g.get('carpet', {}).get('mesh_size_m', 0) * 1e3:g}-mm mesh"


def is_mode_wall(spec):
    """The mode as calibrated: its own wall on the decks' mesh."""
    if mesh_text(spec):
        return False
    w, (gamma, zone, eps) = wall_as_run(spec), mode_wall()
    same = lambda a, b: abs(a - b) <= 1e-9 * abs(b)  # noqa: E731
    return (w.get("normal_model") == "COHESIVE_ZONE" and w.get("tangential_model") == "MOLLIFIED_COULOMB" and
            same(w.get("cohesion_j_per_m2", 0), gamma) and same(w.get("cohesive_zone_length_m", 0), zone) and
            same(w.get("slip_velocity_m_per_s", 0), eps) and same(w.get("friction_coefficient", 0), 1.0) and
            w.get("legacy_friction_cap", False))


def floor_statistics(friction_csv):
    """Cilia on the floor per frame (any contact node) from the field's start: mean, min, max."""
    per_frame = {}
    with open(friction_csv) as f:
        for r in csv.DictReader(f):
            if float(r["time_s"]) < FIELD_START_S - 1e-9:
                continue
            per_frame.setdefault(int(r["frame"]), 0)
            if int(r["contact_nodes"]) > 0:
                per_frame[int(r["frame"])] += 1
    v = list(per_frame.values())
    return {"cilia_on_floor_mean": sum(v) / len(v), "cilia_on_floor_min": min(v), "cilia_on_floor_max": max(v),
            "frames": len(v)}


def collect(run, name, preset):
    summary = json.load(open(os.path.join(run, "summary.json")))
    if not summary.get("complete"):
        sys.exit(f"design_table.py: {run}: the run is not complete (summary.json complete = false)")
    out = os.path.join(RUNS, name)
    os.makedirs(out, exist_ok=True)
    for f in ("summary.json", "spec.json", "centroid.csv"):
        shutil.copy(os.path.join(run, f), out)
    subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "machine_paths.py"), "--fix-spec",
                    os.path.join(out, "spec.json")], check=True)  # the decks by their relative path
    meta = {"preset": preset, **floor_statistics(os.path.join(run, "friction.csv"))}
    with open(os.path.join(out, "design_run.json"), "w") as f:
        json.dump(meta, f, indent=2)
        f.write("\n")


def faithful_means():
    checks = {c["id"]: c for c in json.load(open(CHECKS))["checks"]}
    return {p: stats(v.values()) for p, v in checks["fig5b-fastest"]["groups"].items()}


def short(x):
    """1e-05 -> 1e-5, 0.0001 -> 1e-4, 0.015 -> 0.015."""
    text = f"{x:g}" if x >= 1e-3 else f"{x:.0e}"
    return text.replace("e-0", "e-")


def wall_key(spec):
    w = wall_as_run(spec)
    return (mesh_text(spec), not w.get("legacy_friction_cap", False), w.get("cohesion_j_per_m2", 0),
            w.get("cohesive_zone_length_m", 0), w.get("slip_velocity_m_per_s", 0), w.get("friction_coefficient", 0),
            w.get("agitation_load_n", 0))


def wall_text(spec):
    w = wall_as_run(spec)
    if w.get("normal_model") != "COHESIVE_ZONE":
        return "the decks' wall"
    parts = [f"γ {w['cohesion_j_per_m2']:g}", f"δ_c {w['cohesive_zone_length_m'] * 1e6:g} µm"]
    if w.get("tangential_model") == "MOLLIFIED_COULOMB":
        parts.append(f"ε_v {short(w['slip_velocity_m_per_s'])}")
    else:
        parts.append(w.get("tangential_model", "").lower())
    parts.append(f"μ {w.get('friction_coefficient', 0):g}")
    if w.get("agitation_load_n", 0):
        parts.append(f"F_ag {w['agitation_load_n'] * 1e3:g} mN")  # docs/contact.md §4.8
    if not w.get("legacy_friction_cap", False):
        # mu (F_ne + 2 F_po), docs/contact.md §4.2, instead of the decks' legacy mu F_ne
        parts.append("documented cap")
    return ", ".join(parts) + mesh_text(spec)


# One design-mode run as the tables read it; halves is (first, second) in mm, or None off a crawler.
Row = collections.namedtuple(
    "Row", "preset key wall crawl ref ratio floor lifts steps wall_s name mode faithful halves")


def rows():
    faithful = faithful_means()
    out = []
    for name in sorted(os.listdir(RUNS)):
        d = os.path.join(RUNS, name)
        s, spec = json.load(open(os.path.join(d, "summary.json"))), json.load(open(os.path.join(d, "spec.json")))
        meta = json.load(open(os.path.join(d, "design_run.json")))
        preset, crawl = meta["preset"], s["displacement_per_cycle_mm"]
        if preset in faithful:
            mean, se, n, _ = faithful[preset]
            ref, ratio = f"{fmt(mean)} ± {se:.3f} ({n})", f"{crawl / mean:.2f}".replace("-", "−")
        else:
            ref, ratio = "—", "—"
        floor = (f"{meta['cilia_on_floor_mean']:.1f} ({meta['cilia_on_floor_min']}-"
                 f"{meta['cilia_on_floor_max']})")
        halves = cycle_halves(os.path.join(d, "centroid.csv"), spec) if preset.startswith("crawl-") else None
        out.append(Row(preset, wall_key(spec), wall_text(spec), crawl, ref, ratio, floor, s["contact"]["liftoffs"],
                       s["steps"], s["wall_seconds"], name, is_mode_wall(spec), faithful.get(preset), halves))
    order = {p: i for i, p in enumerate(faithful)}
    out.sort(key=lambda r: (order.get(r.preset, 99), r.key))
    return out


def table(runs):
    lines = ["| preset | design wall (J/m², m/s) | crawl, mm per cycle | first / second half-cycle, mm | "
             "faithful: mean ± SE (seeds) | design / faithful | cilia on the floor (of 20) | lift-offs in the frames | steps | wall s "
             "(one thread) | run |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        halves = " / ".join(fmt(h) for h in r.halves) if r.halves else "—"
        lines.append(f"| {r.preset} | {r.wall} | **{fmt(r.crawl)}** | {halves} | {r.ref} | {r.ratio} | {r.floor} | "
                     f"{r.lifts} | {r.steps:,} | {r.wall_s:,.0f} | `{r.name}` |")
    return "\n".join(lines)


def verdict(crawl, faithful):
    """issue 34's target: the direction right and the crawl within max(0.3 mm, 25 %) of the faithful mean."""
    mean = faithful[0]
    bound = max(0.3, 0.25 * abs(mean))
    off = crawl - mean
    if abs(off) <= bound and (crawl > 0) == (mean > 0):
        return f"met ({fmt(off)} mm, within ±{bound:.2f})"
    direction = "right" if (crawl > 0) == (mean > 0) else "**wrong**"
    return f"**missed** by {abs(off) - bound:.2f} mm ({fmt(off)} against ±{bound:.2f}); direction {direction}"


def mode_table(runs):
    gamma, zone, eps = mode_wall()
    lines = [f"| preset | faithful: mean ± SE (seeds) | the mode (γ {gamma:g} J/m², δ_c {zone * 1e6:g} µm, ε_v {short(eps)} m/s) "
             "| design / faithful | target: direction, within max(0.3 mm, 25 %) |", "|---|---|---|---|---|"]
    for r in runs:
        if r.mode and r.faithful:
            role = " — fitted on it" if r.preset == CALIBRATED_ON else ""
            lines.append(f"| {r.preset} | {r.ref} | **{fmt(r.crawl)}** | {r.ratio} | "
                         f"{verdict(r.crawl, r.faithful)}{role} |")
    return "\n".join(lines)


def cycle_halves(centroid_csv, spec):
    """The centroid's x advance (mm) over the first and the second half of the first field cycle."""
    field = spec["field"]
    start, period = field.get("start_time_s", 0.0), 360.0 / field["rotation_rate_deg_per_s"]
    with open(centroid_csv) as f:
        points = [(float(r["time_s"]), float(r["x_m"]) * 1e3) for r in csv.DictReader(f)]

    def x_at(t):
        time, x = min(points, key=lambda p: abs(p[0] - t))
        if abs(time - t) > 0.051:
            sys.exit(f"design_table.py: {centroid_csv} has no frame near {t:.2f} s")
        return x
    x0, xh, x1 = x_at(start), x_at(start + period / 2), x_at(start + period)
    return xh - x0, x1 - xh


def faithful_halves():
    """Each preset's faithful first-cycle halves from the committed noisy runs that have a centroid
    (results/runs/PRESET-seedN-12s*)."""
    out = {}
    for name in sorted(os.listdir(FAITHFUL_RUNS)):
        m = re.fullmatch(r"(crawl-[a-z]+-\d+d)-seed\d+-12s(-\d+cycles)?", name)
        path = os.path.join(FAITHFUL_RUNS, name, "centroid.csv")
        if m and os.path.exists(path):
            spec = json.load(open(os.path.join(FAITHFUL_RUNS, name, "spec.json")))
            out.setdefault(m.group(1), []).append(cycle_halves(path, spec))
    return out


def halves_table(runs):
    faithful = faithful_halves()
    lines = ["| preset | the mode: first / second half-cycle, mm | faithful: first / second half-cycle, mm, mean "
             "(each seed) | runs |", "|---|---|---|---|"]
    for r in runs:
        if not r.mode or not r.halves:
            continue
        first, second = r.halves
        seeds = faithful.get(r.preset, [])
        if seeds:
            f1, f2 = (sum(h[i] for h in seeds) / len(seeds) for i in (0, 1))
            each = ", ".join(f"{fmt(a)} / {fmt(b)}" for a, b in seeds)
            ref = f"{fmt(f1)} / {fmt(f2)} ({each})"
        else:
            ref = "— (no committed centroid)"
        lines.append(f"| {r.preset} | {fmt(first)} / **{fmt(second)}** | {ref} | {len(seeds)} |")
    return "\n".join(lines)


def wave_table(runs):
    """Each wave number's antiplectic and symplectic crawls split into the part they share (the
    stroke's own, (anti + sym)/2) and the part of opposite sign (the wave's, (anti - sym)/2), for
    the faithful means and the mode on the decks' mesh."""
    faithful, mode = faithful_means(), {r.preset: r.crawl for r in runs if r.mode}
    lines = ["| wave | faithful: shared (stroke) / opposite (wave), mm per cycle | the mode: shared / opposite | "
             "mode − faithful: shared / opposite |", "|---|---|---|---|"]
    for k in ("6d", "10d", "20d"):
        a, s = f"crawl-anti-{k}", f"crawl-sym-{k}"
        if a not in faithful or s not in faithful or a not in mode or s not in mode:
            continue
        fb, fw = (faithful[a][0] + faithful[s][0]) / 2, (faithful[a][0] - faithful[s][0]) / 2
        mb, mw = (mode[a] + mode[s]) / 2, (mode[a] - mode[s]) / 2
        lines.append(f"| {k} | {fmt(fb)} / {fmt(fw)} | {fmt(mb)} / {fmt(mw)} | {fmt(mb - fb)} / {fmt(mw - fw)} |")
    if "crawl-anti-0d" in faithful and "crawl-anti-0d" in mode:
        f0, m0 = faithful["crawl-anti-0d"][0], mode["crawl-anti-0d"]
        lines.append(f"| 0d (no wave: anti-0d alone) | {fmt(f0)} / — | {fmt(m0)} / — | {fmt(m0 - f0)} / — |")
    return "\n".join(lines)


def page_with_table():
    text, runs = open(PAGE).read(), rows()
    new = text
    for begin, end, make in ((BEGIN, END, table), (MODE_BEGIN, MODE_END, mode_table),
                             (HALVES_BEGIN, HALVES_END, halves_table), (WAVE_BEGIN, WAVE_END, wave_table)):
        new = put(new, begin, end, make(runs), PAGE)
    return text, new


def main(argv):
    if argv[:1] == ["collect"]:
        if len(argv) != 4:
            sys.exit("usage: design_table.py collect RUN NAME PRESET")
        collect(*argv[1:])
        argv = []
    old, new = page_with_table()
    if argv == ["--check"]:
        if old != new:
            print(f"{PAGE}: the design-mode table is not what results/runs/design-mode gives; run "
                  "scripts/design_table.py", file=sys.stderr)
            return 1
        return 0
    if argv:
        sys.exit(__doc__)
    if new != old:
        open(PAGE, "w").write(new)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
