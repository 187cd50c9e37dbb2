#!/usr/bin/env bash
# Carries an unfinished paper_checks / `metachron run` directory, or a `metachron optimize` study
# folder, from one working machine to the next (studies/README.md): a run of more hours than a
# sitting has goes on from its last checkpoint only where its directory survives, and here only
# the repository does.
#   scripts/study.sh save RUN_DIR NAME      RUN_DIR -> studies/NAME.tar.xz (+ the revision)
#   scripts/study.sh restore NAME OUT_DIR   studies/NAME.tar.xz -> OUT_DIR/<the run's folder>
# `save` may be run while the run goes on: the checkpoint is archived before the result files,
# which only grow, and a resume truncates them to the sizes the checkpoint recorded. A study
# folder (it holds study.db) is archived with its trials' finished runs (their small files, no
# checkpoints): `metachron optimize STUDY.json --out OUT_DIR/<folder> --resume` reruns the trials
# that were in flight.
# METACHRON_STUDIES_DIR replaces studies/ (the tests use a scratch one).
set -euo pipefail
usage() { sed -n 5,6p "$0" | sed 's/^# *//' >&2; exit 2; }
[ $# -eq 3 ] || usage
repo=$(cd "$(dirname "$0")/.." && pwd)
studies=${METACHRON_STUDIES_DIR:-$repo/studies}

# The archive's parts, for both kinds: NAME checked, an empty folder staged for the run's files
# (removed on exit), and the staged folder packed with the checkout's revision.
check_name() {
  case "$1" in *[!A-Za-z0-9._-]*|'') echo "study.sh: NAME: letters, digits, . _ - only" >&2; exit 2;; esac
}
stage_folder() {  # sets stage and base
  base=$(basename "$1")
  stage=$(mktemp -d) && trap 'rm -rf "$stage"' EXIT
  mkdir -p "$stage/$base"
}
pack() {  # NAME FROM
  mkdir -p "$studies"
  { git -C "$repo" describe --always --dirty --abbrev=40 2>/dev/null || echo "unknown (not a git checkout)"; } > "$stage/$base/REVISION"
  tar -C "$stage" --owner=0 --group=0 --numeric-owner -cJf "$studies/$1.tar.xz.tmp" "$base"
  mv "$studies/$1.tar.xz.tmp" "$studies/$1.tar.xz"
  echo "study.sh: $studies/$1.tar.xz ($(du -h "$studies/$1.tar.xz" | cut -f1)) from $2"
}

save_design_study() {
  local run="$1" name="$2"
  check_name "$name"
  stage_folder "$run"
  # A copy of the database through SQLite itself: consistent even while the study writes to it.
  /usr/bin/python3 -c 'import sqlite3, sys; a = sqlite3.connect(sys.argv[1]); b = sqlite3.connect(sys.argv[2]); a.backup(b); b.close()' \
    "$run/study.db" "$stage/$base/study.db"
  for f in trials.csv best_spec.json; do
    if [ -f "$run/$f" ]; then cp "$run/$f" "$stage/$base/"; fi
  done
  for trial in "$run"/runs/*/; do
    [ -f "$trial/summary.json" ] || continue   # in flight: rerun by --resume
    mkdir -p "$stage/$base/runs/$(basename "$trial")"
    for f in spec.json summary.json tips.csv friction.csv centroid.csv; do
      if [ -f "$trial/$f" ]; then cp "$trial/$f" "$stage/$base/runs/$(basename "$trial")/"; fi
    done
  done
  # Nothing of this machine's paths in the archive: the trials' run folders named relative to the
  # study folder (trials.csv, the database's job records), the decks as ../shared/reference/...
  # (the trials' specs are records; a resumed study runs new trials from the study file).
  /usr/bin/python3 - "$(cd "$run" && pwd)/" "$stage/$base" <<'PY'
import os, sqlite3, sys
prefix, folder = sys.argv[1], sys.argv[2]
path = os.path.join(folder, "trials.csv")
if os.path.exists(path):
    with open(path) as f:
        text = f.read()
    with open(path, "w") as f:
        f.write(text.replace(prefix, ""))
with sqlite3.connect(os.path.join(folder, "study.db")) as db:
    db.execute("UPDATE trial_user_attributes SET value_json = replace(value_json, ?, '')", (prefix,))
PY
  find "$stage/$base" -name '*spec.json' -exec /usr/bin/python3 "$repo/scripts/machine_paths.py" --fix-spec {} \;
  pack "$name" "the design study $run"
}

case "$1" in
  save)
    run="${2%/}" name="$3"
    if [ -f "$run/study.db" ]; then save_design_study "$run" "$name"; exit 0; fi
    [ -f "$run/checkpoint.bin" ] || { echo "study.sh: $run/checkpoint.bin: no checkpoint to save" >&2; exit 2; }
    [ -f "$run/spec.json" ] || { echo "study.sh: $run/spec.json: not a run directory" >&2; exit 2; }
    check_name "$name"
    stage_folder "$run"
    cp "$run/checkpoint.bin" "$stage/$base/"   # first: the files below only grow after it
    for f in spec.json tips.csv friction.csv centroid.csv summary.json; do
      if [ -f "$run/$f" ]; then cp "$run/$f" "$stage/$base/"; fi
    done
    pack "$name" "$run"
    ;;
  restore)
    name="$2" out="${3%/}"
    archive="$studies/$name.tar.xz"
    [ -f "$archive" ] || { echo "study.sh: $archive: no such study" >&2; exit 2; }
    base=$(tar -tJf "$archive" | awk -F/ 'NR == 1 { print $1 }')
    if [ -e "$out/$base/checkpoint.bin" ] || [ -e "$out/$base/study.db" ]; then
      echo "study.sh: $out/$base already holds a run; restore into another OUT_DIR" >&2; exit 2
    fi
    mkdir -p "$out"
    tar -C "$out" -xJf "$archive"
    echo "study.sh: restored into $out/$base"
    ;;
  *) usage ;;
esac
