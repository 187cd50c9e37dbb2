#!/usr/bin/env python3
"""README.md's "How long the presets take" table from the run summaries in results/runs/ (each
summary.json's wall_seconds, field_cycles, solver and threads, as the runs wrote them): the
timings on the README are measured, not copied by hand.

    scripts/timings_table.py            # rewrites the table between README's timings markers
    scripts/timings_table.py --check    # exit 1 when README's table is not what the runs give
"""
import glob
import json
import os
import sys

from page_table import put

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
RUNS = os.path.join(ROOT, "results", "runs")
README = os.path.join(ROOT, "README.md")
BEGIN = "<!-- timings:begin (scripts/timings_table.py writes this table from results/runs/*/summary.json) -->"
END = "<!-- timings:end -->"

# (row label, solver label, which runs: a predicate on the run folder's name and summary)
ROWS = [
    ("`examples/first_cycle.json` (a clamped single cilium, Fig. 2), one 12-s cycle", "IMPLICIT, 1 thread",
     lambda name, s: name.startswith("single-cilium-") and s["solver"].startswith("implicit")),
    ("`crawl-anti-6d` on the deck's mesh, one 12-s cycle, no noise (tips glued to the decks' adhesive floor: "
     "it does not crawl)", "IMPLICIT, 1 thread",
     lambda name, s: name.startswith("crawl-") and s["solver"].startswith("implicit")),
    ("`crawl-*` on the decks' meshes, one 12-s cycle, the decks' noise (the paper's conditions)",
     "EXPLICIT multi-rate, 1 thread", lambda name, s: name.startswith("crawl-") and s.get("multi_rate")),
    ("`rolling` on the deck's mesh, one 12-s cycle, the deck's noise, every load", "EXPLICIT multi-rate, 1 thread",
     lambda name, s: name.startswith("rolling-") and s.get("multi_rate")),
]


def duration(seconds):
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min"


def table():
    runs = []
    for path in sorted(glob.glob(os.path.join(RUNS, "*", "summary.json"))):
        with open(path) as f:
            runs.append((os.path.basename(os.path.dirname(path)), json.load(f)))
    lines = ["| what | solver | wall time per field cycle (runs) |", "|---|---|---|"]
    for label, solver, chosen in ROWS:
        per_cycle = [s["wall_seconds"] / s["field_cycles"] for name, s in runs
                     if chosen(name, s) and s.get("complete") and s.get("field_cycles", 0) >= 1]
        if not per_cycle:
            raise SystemExit(f"timings_table.py: no finished run in results/runs for the row '{label}'")
        lo, hi = min(per_cycle), max(per_cycle)
        a, b = duration(lo), duration(hi)
        span = a if a == b else (f"{a.split()[0]}-{b}" if a.split()[1] == b.split()[1] else f"{a}-{b}")
        lines.append(f"| {label} | {solver} | {span} ({len(per_cycle)} run{'s' if len(per_cycle) > 1 else ''}) |")
    return "\n".join(lines)


def with_table(text):
    return put(text, BEGIN, END, table(), "README.md")


def main():
    with open(README, encoding="utf-8") as f:
        text = f.read()
    new = with_table(text)
    if "--check" in sys.argv[1:]:
        if new != text:
            print("README.md's timings table is not what results/runs gives: run scripts/timings_table.py",
                  file=sys.stderr)
            return 1
        print("README.md's timings table matches results/runs")
        return 0
    with open(README, "w", encoding="utf-8") as f:
        f.write(new)
    print("wrote README.md's timings table")
    return 0


if __name__ == "__main__":
    sys.exit(main())
