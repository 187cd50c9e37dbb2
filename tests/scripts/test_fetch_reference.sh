#!/usr/bin/env bash
# scripts/fetch-reference.sh against a local copy of the upstream repository's layout (no
# network): it maps every file into the tests' layout byte for byte, writes the y and z force
# files the repository may leave out, and refuses a damaged file without writing anything.
# The upstream copy is built from the reference data itself, so this needs it (exit 77: skip).
set -euo pipefail
script=${1:?usage: test_fetch_reference.sh SCRIPT REFERENCE_DIR}
ref=${METACHRON_REFERENCE_DIR:-${2:?}}
if [ ! -f "$ref/crawling/robot_20x1.lam" ]; then
  echo "reference data missing: $ref (the published decks: scripts/fetch-reference.sh fetches them)"
  [ "${METACHRON_REQUIRE_REFERENCE:-}" = 1 ] && exit 1
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
u=$tmp/upstream/lammps_simulations
put() { mkdir -p "$(dirname "$u/$2")"; cp "$ref/$1" "$u/$2"; }
put single_cilium/cilium.lam single_cilium/br80mT_angle0/3d_loco_cilium-cube-lattice.lam
put single_cilium/gravity.txt single_cilium/br80mT_angle0/gravity.txt
for d in x y z; do put single_cilium/angle0_force$d.txt single_cilium/br80mT_angle0/robot_m06_br0ba0_force$d.txt; done
put single_cilium/angle90_forcex.txt single_cilium/br80mT_angle90/robot_m06_br90ba0_forcex.txt  # no y, z
put metachronal_antiplectic/carpet_8x1.lam metachronal_wave/antiplectic/36mm_0_8mm-cube-lattice.lam
put metachronal_antiplectic/gravity.txt metachronal_wave/antiplectic/gravity.txt
for d in x y z; do put metachronal_antiplectic/force$d.txt metachronal_wave/antiplectic/robot_m06_br0ba0_force$d.txt; done
put crawling/robot_20x1.lam soft_robot_crawling/loco_20x1.lam
put crawling/gravity.txt soft_robot_crawling/force_files/gravity.txt
for p in anti_0d anti_6d sym_6d; do put crawling/${p}_forcex.txt soft_robot_crawling/force_files/${p}_forcex.txt; done

"$script" --from "$tmp/upstream" "$tmp/out" > "$tmp/log"
for dir in single_cilium metachronal_antiplectic crawling; do
  diff -r "$ref/$dir" "$tmp/out/$dir" || { echo "FAIL: $dir differs"; exit 1; }
done
grep -q "24 files checked" "$tmp/log" || { echo "FAIL: unexpected report"; cat "$tmp/log"; exit 1; }

# One changed byte: refused, naming the file, and nothing written.
printf 'X' | dd of="$u/soft_robot_crawling/loco_20x1.lam" bs=1 seek=3000 conv=notrunc status=none
if "$script" --from "$tmp/upstream" "$tmp/out2" 2> "$tmp/err"; then
  echo "FAIL: a damaged deck was accepted"; exit 1
fi
grep -q "crawling/robot_20x1.lam" "$tmp/err" || { echo "FAIL: error does not name the file"; cat "$tmp/err"; exit 1; }
[ ! -e "$tmp/out2" ] || { echo "FAIL: something was written for a damaged deck"; exit 1; }
echo "ok: fetch-reference maps, completes and checks the decks"
