#!/usr/bin/env bash
# Fetches the published LAMMPS decks' inputs (meshes, magnetic force files, gravity files) from
# their public repository into a cache, in the layout that the presets' --reference-dir and the
# tests read, and checks every file against the checksums the tests were written against.
#
#   scripts/fetch-reference.sh [--from CHECKOUT] [DEST]
#
# DEST defaults to ${XDG_CACHE_HOME:-~/.cache}/metachron/reference. --from uses a checkout (or
# unpacked archive) of the upstream repository already on disk instead of the network.
# The decks carry no license, so metachron never ships them: each user fetches them for
# themself. The LAMMPS trajectories that some parity tests compare against (trajectories/) are
# not published upstream; the tests that need them skip without them.
set -euo pipefail

UPSTREAM_URL=${METACHRON_DECKS_URL:-https://github.com/tengzhang48/Magnetic_Cilia_Carpet_Simulations}
from=""
dest=""
while [ $# -gt 0 ]; do
  case "$1" in
    --from) from=${2:?--from needs a directory}; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fetch-reference: unknown option $1" >&2; exit 2 ;;
    *) dest=$1; shift ;;
  esac
done
dest=${dest:-${XDG_CACHE_HOME:-$HOME/.cache}/metachron/reference}

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if [ -z "$from" ]; then
  echo "fetch-reference: downloading $UPSTREAM_URL ..."
  if command -v git >/dev/null; then
    git clone --quiet --depth 1 "$UPSTREAM_URL" "$work/upstream"
  elif command -v curl >/dev/null; then
    mkdir -p "$work/upstream"
    curl -fsSL "$UPSTREAM_URL/archive/HEAD.tar.gz" | tar -xz -C "$work/upstream" --strip-components 1
  else
    echo "fetch-reference: needs git or curl to download; or pass --from CHECKOUT" >&2
    exit 1
  fi
  from="$work/upstream"
fi
[ -d "$from/lammps_simulations" ] || {
  echo "fetch-reference: $from has no lammps_simulations/ (not a checkout of $UPSTREAM_URL?)" >&2
  exit 1
}

# Each file: <our path> <its path under lammps_simulations/ upstream> <SHA-256 the tests know>.
up=lammps_simulations
files=(
  single_cilium/cilium.lam               single_cilium/br80mT_angle0/3d_loco_cilium-cube-lattice.lam 1bb8ad3b4b61aab09aec49311afce42a17f1bcf0ba9390772bc07bdf75263a27
  single_cilium/gravity.txt              single_cilium/br80mT_angle0/gravity.txt 852c249702c8f31c83da3de09828c27213cb98f0a4d5e62d494537980defcb61
  single_cilium/angle0_forcex.txt        single_cilium/br80mT_angle0/robot_m06_br0ba0_forcex.txt ea198466ac41e70f6ed1aab7998cdf962069b5381a31b335aa9de75695f91a4c
  single_cilium/angle0_forcey.txt        single_cilium/br80mT_angle0/robot_m06_br0ba0_forcey.txt fd68af1302cf18bb67ba77940e4d0ff8838424d9acc1a24726074ab8f6a94fbc
  single_cilium/angle0_forcez.txt        single_cilium/br80mT_angle0/robot_m06_br0ba0_forcez.txt fd68af1302cf18bb67ba77940e4d0ff8838424d9acc1a24726074ab8f6a94fbc
  single_cilium/angle90_forcex.txt       single_cilium/br80mT_angle90/robot_m06_br90ba0_forcex.txt 61b88d06b9e8305fb9a083599a427d20b0ceca312e9bf7534f7bcc0218fd8101
  single_cilium/angle90_forcey.txt       single_cilium/br80mT_angle90/robot_m06_br90ba0_forcey.txt fd68af1302cf18bb67ba77940e4d0ff8838424d9acc1a24726074ab8f6a94fbc
  single_cilium/angle90_forcez.txt       single_cilium/br80mT_angle90/robot_m06_br90ba0_forcez.txt fd68af1302cf18bb67ba77940e4d0ff8838424d9acc1a24726074ab8f6a94fbc
  metachronal_antiplectic/carpet_8x1.lam metachronal_wave/antiplectic/36mm_0_8mm-cube-lattice.lam 82f29c7ae48996ea10dc0d8aacaaa52ebe18929d0fe1eb6e84e27cf7a8b49eda
  metachronal_antiplectic/gravity.txt    metachronal_wave/antiplectic/gravity.txt f9ce3fdc58a1643769df7faa2a3f60328ccb7f1ce45720857062ddaff1c9dfac
  metachronal_antiplectic/forcex.txt     metachronal_wave/antiplectic/robot_m06_br0ba0_forcex.txt 3732f056d3674a237b8fcc1119a871c7d369c2c1d0bafcd547220477ea951d05
  metachronal_antiplectic/forcey.txt     metachronal_wave/antiplectic/robot_m06_br0ba0_forcey.txt 2a294312357254c08ff39c84a9e4fce7aae02629367a3723d13a756688b09480
  metachronal_antiplectic/forcez.txt     metachronal_wave/antiplectic/robot_m06_br0ba0_forcez.txt 2a294312357254c08ff39c84a9e4fce7aae02629367a3723d13a756688b09480
  crawling/robot_20x1.lam                soft_robot_crawling/loco_20x1.lam f75a1e1fc0eb2d7a160c37cebd7f81efcd0c873948cd0759426de01920e33031
  crawling/gravity.txt                   soft_robot_crawling/force_files/gravity.txt d0b247c0f54ac90263c3c5f4881d2d952d1664c892e512049ff3d4dcff02ea80
  crawling/anti_0d_forcex.txt            soft_robot_crawling/force_files/anti_0d_forcex.txt 6c34d60942bf24c26d0b38d1b8e5062d7866b4dc315f90bf91549325dc9b4449
  crawling/anti_0d_forcey.txt            soft_robot_crawling/force_files/anti_0d_forcey.txt ba249adb4c3c7422d5d4e6a9c3392567ffcac3533824746959929b76f9d10ef4
  crawling/anti_0d_forcez.txt            soft_robot_crawling/force_files/anti_0d_forcez.txt ba249adb4c3c7422d5d4e6a9c3392567ffcac3533824746959929b76f9d10ef4
  crawling/anti_6d_forcex.txt            soft_robot_crawling/force_files/anti_6d_forcex.txt d91557d7607581f5ee24a3512a20bdd3fccd0ec5772c124cff96a11a1a7a10a1
  crawling/anti_6d_forcey.txt            soft_robot_crawling/force_files/anti_6d_forcey.txt ba249adb4c3c7422d5d4e6a9c3392567ffcac3533824746959929b76f9d10ef4
  crawling/anti_6d_forcez.txt            soft_robot_crawling/force_files/anti_6d_forcez.txt ba249adb4c3c7422d5d4e6a9c3392567ffcac3533824746959929b76f9d10ef4
  crawling/sym_6d_forcex.txt             soft_robot_crawling/force_files/sym_6d_forcex.txt 7eea2b004fcf10c4f9fbb22d1948d6d9c45f89381bc1d003ce06721d9f2e72d4
  crawling/sym_6d_forcey.txt             soft_robot_crawling/force_files/sym_6d_forcey.txt ba249adb4c3c7422d5d4e6a9c3392567ffcac3533824746959929b76f9d10ef4
  crawling/sym_6d_forcez.txt             soft_robot_crawling/force_files/sym_6d_forcez.txt ba249adb4c3c7422d5d4e6a9c3392567ffcac3533824746959929b76f9d10ef4
)

# The decks' fields lie along +x, so their y and z force files are all zero; where the
# repository leaves one out it is written here in the decks' format (the checksum still decides).
zero_force_file() {  # zero_force_file LIKE OUT: as many rows as the x file LIKE
  local n
  n=$(head -n 1 "$1" | tr -d '[:space:]')
  { echo "$n"; awk -v n="$n" 'BEGIN { for (i = 1; i <= n; ++i) printf "%d%16.10f\n", i, 0 }'; } > "$2"
}

stage="$work/stage"
bad=0
for ((k = 0; k < ${#files[@]}; k += 3)); do
  ours=${files[k]} theirs=$up/${files[k + 1]} want=${files[k + 2]}
  mkdir -p "$stage/$(dirname "$ours")"
  if [ -f "$from/$theirs" ]; then
    cp "$from/$theirs" "$stage/$ours"
  elif [[ $ours == *force[yz].txt ]] && [ -f "$from/${theirs%force[yz].txt}forcex.txt" ]; then
    zero_force_file "$from/${theirs%force[yz].txt}forcex.txt" "$stage/$ours"
  else
    echo "fetch-reference: missing upstream: $theirs (for $ours)" >&2
    bad=1
    continue
  fi
  got=$(sha256sum "$stage/$ours" | cut -d' ' -f1)
  if [ "$got" != "$want" ]; then
    echo "fetch-reference: $ours (from $theirs) differs from the file the tests know (sha256 $got)" >&2
    bad=1
  fi
done
if [ "$bad" != 0 ]; then
  echo "fetch-reference: nothing written to $dest" >&2
  exit 1
fi

mkdir -p "$dest"
dest=$(cd "$dest" && pwd)
cp -r "$stage"/. "$dest"/
rev=$(git -C "$from" rev-parse HEAD 2>/dev/null || echo unknown)
printf 'Inputs of the published LAMMPS decks, fetched by metachron scripts/fetch-reference.sh\nfrom %s (commit %s) on %s. Not licensed for redistribution.\n' \
  "$UPSTREAM_URL" "$rev" "$(date -u +%Y-%m-%d)" > "$dest/FETCHED.txt"
echo "fetch-reference: $((${#files[@]} / 3)) files checked and written to $dest"
default_dest=${XDG_CACHE_HOME:-$HOME/.cache}/metachron/reference
if [ -d "$default_dest" ] && [ "$dest" = "$(cd "$default_dest" && pwd)" ]; then
  # The cache is where --decks, the tests and CMake look (after METACHRON_REFERENCE_DIR).
  echo "  next: metachron run --preset crawl-anti-6d --decks --out out/crawl --set solver.multi_rate=true --set solver.time_step_s=0"
else
  echo "  next: METACHRON_REFERENCE_DIR=$dest metachron run --preset crawl-anti-6d --decks --out out/crawl --set solver.multi_rate=true --set solver.time_step_s=0"
fi
