#!/usr/bin/env python3
"""Keeps the committed results free of this machine's paths (results/README.md). A run made with
`--decks` records the decks' files by their absolute path in its spec.json; the committed copy
names them as the paper_checks runs do, relative to the checkout: ../shared/reference/....

    scripts/machine_paths.py --check          # exit 1 naming each committed file with an absolute path
    scripts/machine_paths.py --fix            # rewrites results/runs/**/spec.json to the relative form
    scripts/machine_paths.py --fix-spec FILE  # one spec.json (scripts/design_table.py collect uses it)
"""
import json
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
RESULTS = os.path.join(ROOT, "results")
# An absolute path in a string: a root folder of a machine, not a URL's or a unit's slash.
ABSOLUTE = re.compile(r"(?<![A-Za-z0-9_.:/-])/(?:work|root|home|tmp|mnt|opt|srv|var|Users|data)/[^\s\"',;)]*")
REFERENCE = "../shared/reference"


# A decks file named by an absolute path, as a JSON string: "<anything>/reference/<deck file>".
DECKS_PATH = re.compile(r'"/[^"]*?/reference/([^"]*)"')


def fix_spec(path):
    """Rewrites the decks' absolute paths in one spec.json as text (the rest of the file as it was)."""
    with open(path) as f:
        text = f.read()
    fixed = DECKS_PATH.sub(lambda m: f'"{REFERENCE}/{m.group(1)}"', text)
    json.loads(fixed)  # still a spec
    if fixed != text:
        with open(path, "w") as f:
            f.write(fixed)
        return True
    return False


def offenders():
    out = []
    for folder, _, files in os.walk(RESULTS):
        for name in sorted(files):
            if not name.endswith((".json", ".csv", ".md", ".txt")):
                continue
            path = os.path.join(folder, name)
            with open(path, errors="replace") as f:
                m = ABSOLUTE.search(f.read())
            if m:
                out.append((os.path.relpath(path, ROOT), m.group(0)))
    return sorted(out)


def main(argv):
    if argv == ["--check"]:
        bad = offenders()
        for path, example in bad:
            print(f"{path}: holds a machine path ({example}); scripts/machine_paths.py --fix", file=sys.stderr)
        return 1 if bad else 0
    if argv == ["--fix"]:
        for folder, _, files in os.walk(os.path.join(RESULTS, "runs")):
            if "spec.json" in files and fix_spec(os.path.join(folder, "spec.json")):
                print(os.path.relpath(os.path.join(folder, "spec.json"), ROOT))
        return 0
    if len(argv) == 2 and argv[0] == "--fix-spec":
        fix_spec(argv[1])
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
