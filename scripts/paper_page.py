#!/usr/bin/env python3
"""docs/paper.md from results/paper_checks.json: per check of the paper, its statement,
metachron's figure at the paper's conditions with n and an interval, the verdict (computed here
from the runs and the check's criterion), and where the evidence is.

    scripts/paper_page.py            # writes docs/paper.md
    scripts/paper_page.py --check    # exit 1 when docs/paper.md is not what the data gives
"""
import json
import os
import statistics
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, os.path.join(ROOT, "clients", "python"))
from metachron.stats import stats, welch  # noqa: E402  (the package's, without installing it)
DATA = os.path.join(ROOT, "results", "paper_checks.json")
PAGE = os.path.join(ROOT, "docs", "paper.md")
FIGURES = [
    ("fig2_single_cilia", "Fig. 2: a clamped cilium's tip path over a 12-s cycle at four magnetization angles "
     "(implicit, no noise)"),
    ("fig4_rolling", "Fig. 4 and the 60-mT threshold: the rolling deck's centroid against time at each load, "
     "and the body rotation per cycle of every seed against the load"),
    ("fig5a_10d_pair", "Fig. 5a: anti-10d against sym-10d, each seed's first cycle and the 95 % intervals"),
    ("fig5b_crawl_by_pattern", "Fig. 5b: the crawl per cycle of the seven patterns, every seed and mean ± SE, "
     "the paper's 2.5 mm marked"),
    ("fig6b_7/friction", "Fig. 6b: the floor force x and the contact nodes per cilium over anti-6d's 4 cycles "
     "(seed 3)"),
    ("fig6b_7/tip_x", "Fig. 7: the tips' x bands and the centroid over the same run"),
    ("fig6b_7/tip_paths", "Fig. 7a: every tip's x-z path over the run's last cycle"),
]
DIGITS = {"deg": 1}  # decimals by unit; 3 otherwise


def fmt(x, digits=3):
    return "—" if x != x else f"{x:+.{digits}f}".replace("-", "−")


def figure(values, unit):
    d = DIGITS.get(unit, 3)
    mean, se, n, (lo, hi) = stats(values)
    if n == 1:
        return f"{fmt(mean, d)} {unit} (one seed)"
    return f"{fmt(mean, d)} ± {se:.{d}f} {unit} (mean ± SE, {n} seeds; 95 %: {fmt(lo, d)} to {fmt(hi, d)})"


def cell(text):
    return text.replace("|", "\\|")


def verdict(check):
    """(verdict, what metachron finds), from the runs and the criterion."""
    c, groups, unit = check["criterion"], check["groups"], check["unit"]
    kind = c["kind"]
    if kind == "all_beyond":
        v = list(groups[c["group"]].values())
        ok = all(abs(x) > c["threshold"] for x in v)
        return ("agrees" if ok else "disagrees"), f"{sum(abs(x) > c['threshold'] for x in v)} of {len(v)} seeds: " + figure(v, unit)
    if kind == "report":
        return "open", figure(groups[c["group"]].values(), unit)
    if kind == "threshold":
        rolls = {float(load): all(abs(x) > c["threshold"] for x in runs.values()) for load, runs in groups.items()}
        below = max((l for l, r in rolls.items() if not r), default=float("nan"))
        above = min((l for l, r in rolls.items() if r), default=float("nan"))
        paper = c["paper_load"]
        per = c["load_per_mt"]
        where = (f"between {below:g} and {above:g} Pa (the paper's {below / per:.0f}-{above / per:.0f} mT; "
                 f"{sum(len(r) for r in groups.values())} runs at {len(groups)} loads)")
        ok = below < paper <= above
        return ("agrees" if ok else "disagrees"), where + ("" if ok else f": the paper's {paper / per:.0f} mT lies outside")
    if kind == "opposite":
        pos, neg = groups[c["positive"]].values(), groups[c["negative"]].values()
        _, _, _, (plo, _) = stats(pos)
        _, _, _, (_, nhi) = stats(neg)
        ok = plo > 0 and nhi < 0
        return ("agrees" if ok else "disagrees"), (f"{c['positive']} {figure(pos, unit)}; {c['negative']} {figure(neg, unit)}")
    if kind == "largest":
        means = {g: statistics.mean(v.values()) for g, v in groups.items()}
        order = sorted(means, key=means.get, reverse=True)
        ok = order[0] == c["group"]
        ranking = ", ".join(f"{g.replace('crawl-', '')} {fmt(means[g])} ({len(groups[g])})" for g in order)
        first, second = order[0], order[1]
        t, dof, p = welch(list(groups[first].values()), list(groups[second].values()))
        test = (f"; {first.replace('crawl-', '')} against the next, {second.replace('crawl-', '')}: Welch t {t:.2f}, "
                f"{dof:.1f} dof, one-sided p {p:.3f}")
        # The ranking is a test: the group must lead the next by Welch's t at one-sided p < 0.05;
        # leading without it is open, and another group leading is a disagreement.
        verdict_word = ("agrees" if p < 0.05 else "open") if ok else "disagrees"
        return verdict_word, f"ranking by mean (seeds): {ranking}{test}"
    if kind == "fraction":
        v = groups[c["group"]].values()
        mean = statistics.mean(v)
        ratio = mean / c["paper_value"]
        ok = abs(ratio - 1) <= c["agree_within"]
        return ("agrees" if ok else "disagrees"), f"{figure(v, unit)}: {ratio:.0%} of the paper's {c['paper_value']:g}"
    raise ValueError(f"{check['id']}: unknown criterion kind {kind!r}")


def page(data):
    lines = [
        "# Does metachron reproduce the paper?",
        "",
        "Generated by `scripts/paper_page.py` from `results/paper_checks.json` (one value per run, by the",
        "commands in docs/validation.md); do not edit by hand. Every figure is at the paper's conditions:",
        "the decks' noise and their 12.0005-s field period. A verdict is computed from the runs and the",
        "check's criterion (in the last column); n is the number of noise seeds.",
        "",
        "| figure | the paper | metachron | verdict | criterion, evidence |",
        "|---|---|---|---|---|",
    ]
    for check in data["checks"]:
        v, found = verdict(check)
        lines.append(f"| {cell(check['figure'])} | {cell(check['statement'])} | {cell(check['quantity'] + ': ' + found)} | "
                     f"**{v}** | {cell(check['criterion']['text'] + '; ' + check['evidence'])} |")
    lines += ["", "Conditions of each check:", ""]
    for check in data["checks"]:
        lines.append(f"- **{check['id']}** ({check['figure']}): {check['conditions']}.")
    lines += ["", "## Figures, ours beside the paper's", "",
              "Drawn from `results/` (paper_checks.json and the run folders' small files in results/runs/) by",
              "`metachron plot results --out docs/figures`; ctest `PaperFigures.DrawnFromTheCommittedData` checks",
              "that they are what the data gives.", ""]
    for name, what in FIGURES:
        lines.append(f"- [{name}](figures/{name}.png) — {what}")
    lines += ["", "Not on this page yet: Fig. 3 (the metachronal wave's direction; docs/validation.md has it",
              "without noise), Fig. 5a's centroid against time for every seed (the runs' frames were lost with",
              "their machines before results/ kept them; the per-seed crawl is drawn), Fig. 6-7 across seeds",
              "(one 4-cycle run's are drawn).", ""]
    return "\n".join(lines)


def main():
    with open(DATA, encoding="utf-8") as f:
        text = page(json.load(f))
    if "--check" in sys.argv[1:]:
        with open(PAGE, encoding="utf-8") as f:
            if f.read() != text:
                print(f"{PAGE} is not what {DATA} gives: run scripts/paper_page.py", file=sys.stderr)
                return 1
        print("docs/paper.md matches results/paper_checks.json")
        return 0
    with open(PAGE, "w", encoding="utf-8") as f:
        f.write(text)
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
