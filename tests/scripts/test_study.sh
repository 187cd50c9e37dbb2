#!/usr/bin/env bash
# scripts/study.sh carries a run to another machine: a run archived by `save` and unpacked by
# `restore` somewhere else goes on with `metachron run --resume` to the same files as a run
# never moved; bad arguments exit 2 without writing anything.
set -euo pipefail
study=${1:?usage: test_study.sh STUDY_SH METACHRON EXAMPLE_SPEC}
metachron=${2:?} spec=${3:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export METACHRON_STUDIES_DIR=$tmp/studies
fail() { echo "FAIL: $*" >&2; exit 1; }

# The first sitting: 0.5 s of the example, checkpointed every 0.1 s, archived.
"$metachron" run "$spec" --out "$tmp/first/run-a" --set solver.duration_s=0.5 --checkpoint-every 0.1 --quiet
"$study" save "$tmp/first/run-a" demo > "$tmp/log"
[ -f "$tmp/studies/demo.tar.xz" ] || fail "no archive written"
tar -tJf "$tmp/studies/demo.tar.xz" | grep -q '^run-a/REVISION$' || fail "archive lacks REVISION"
rm -rf "$tmp/first"  # the machine is gone

# The next sitting: restored elsewhere and extended to 1 s.
"$study" restore demo "$tmp/second" > "$tmp/log"
"$metachron" run --resume "$tmp/second/run-a" --set solver.duration_s=1.0 --quiet

# A run of 1 s never stopped, with the same checkpoint interval.
"$metachron" run "$spec" --out "$tmp/whole" --set solver.duration_s=1.0 --checkpoint-every 0.1 --quiet
for f in tips.csv friction.csv centroid.csv; do
  cmp -s "$tmp/second/run-a/$f" "$tmp/whole/$f" || fail "$f differs from the run never moved"
done
[ "$(wc -l < "$tmp/whole/tips.csv")" -gt 10 ] || fail "the runs wrote hardly any frames"

# Refusals, each exit 2 with a line naming what is wrong.
expect2() {
  local what=$1; shift
  set +e; "$@" > "$tmp/out" 2>&1; local rc=$?; set -e
  [ "$rc" -eq 2 ] || fail "$what: exit $rc, not 2"
  grep -q "$what" "$tmp/out" || fail "$what: not named in: $(cat "$tmp/out")"
}
mkdir -p "$tmp/empty"
expect2 "no checkpoint" "$study" save "$tmp/empty" other
expect2 "letters, digits" "$study" save "$tmp/second/run-a" "../escape"
expect2 "no such study" "$study" restore absent "$tmp/third"
expect2 "already holds a run" "$study" restore demo "$tmp/second"
[ ! -e "$tmp/studies/other.tar.xz" ] && [ ! -e "$tmp/third" ] || fail "a refused call wrote something"
echo "study.sh: save / restore / resume bit-identical; refusals ok"
