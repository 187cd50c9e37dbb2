#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/: clang, ASan + UBSan) in build-fuzz/ and runs each for
# SECONDS (default 60) from the seed inputs (made by the code itself: fuzz/make_seeds.cpp, the
# examples) and the regression inputs of fuzz/regressions/<target>/. The corpus grows in
# build-fuzz/corpus/<target>/ from run to run. Prints, per target, the inputs executed and the
# coverage reached; exits 1 when a target crashed, with the input saved under
# build-fuzz/crashes/<target>/ (copy it into fuzz/regressions/<target>/ once fixed: the ordinary
# build replays that folder under ctest, tests/CMakeLists.txt "FuzzRegressions"; a LAMMPS data
# file becomes a string in a unit test instead: the repository holds no data files).
#   scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_jobspec fuzz_lammps_data fuzz_frame_log)
B=build-fuzz

cmake -S . -B "$B" -DCMAKE_CXX_COMPILER=clang++ -DMETACHRON_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$B" -j2 --target make_fuzz_seeds "${targets[@]}"
rm -rf "$B/seeds" && "$B/fuzz/make_fuzz_seeds" "$B/seeds"

failed=0
for t in "${targets[@]}"; do
  mkdir -p "$B/corpus/$t" "$B/crashes/$t"
  inputs=("$B/corpus/$t" "$B/seeds/$t")
  [ -d "fuzz/regressions/$t" ] && inputs+=("fuzz/regressions/$t")
  [ "$t" = fuzz_jobspec ] && inputs+=(examples)
  log="$B/$t.log"
  # -timeout: an input slower than this is a hang; -rss_limit_mb: a parser asking for gigabytes
  # is a bug (a hostile request must not exhaust the daemon's memory).
  set +e
  "$B/fuzz/$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$B/crashes/$t/" "${inputs[@]}" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)
  if [ $rc -ne 0 ]; then
    failed=1
    echo "fuzz.sh: $t FAILED (exit $rc) after ${execs:-?} inputs; ${cov:-no coverage line}; log $log:"
    grep -E 'ERROR|SUMMARY|Test unit written|#[0-9]+ *DONE' "$log" | head -20
  else
    echo "fuzz.sh: $t ok: ${execs:-?} inputs in ${seconds} s, ${cov} (edges covered, features)"
  fi
done
exit $failed
