#!/usr/bin/env bash
# A short fuzzing run, as a ctest test: smoke.sh FUZZER scenario|mot SOURCE_DIR WORK_DIR SECONDS
# Builds WORK_DIR/corpus from the committed seeds (below), then runs FUZZER on it for SECONDS
# with a 5 s limit per input (instrumented, on a possibly busy machine: a scheduler stall must not
# read as a hang; uninstrumented parses take milliseconds). Exit 0 when nothing was found; the
# finding is in WORK_DIR otherwise.
set -euo pipefail
fuzzer=$1 kind=$2 src=$3 work=$4 seconds=$5
corpus=$work/corpus
rm -rf "$corpus" && mkdir -p "$corpus"
seeds=$src/tests/fuzz/seeds
case $kind in
  scenario)
    cp "$src"/scenarios/*.yaml "$seeds"/scenario/*.yaml "$corpus"/
    ;;
  mot)
    # The first byte picks the reader (fuzz_mot_io.cc): 0 gt, 1 det, 2 tracks, 3 seqinfo, 4 metadata.
    n=0
    seed() { { printf "$1"; cat "$2"; } > "$corpus/seed_$n"; n=$((n + 1)); }
    for f in "$seeds"/mot/gt.txt "$src"/tests/eval/data/trackeval_ties/*_gt.txt; do seed '\x00' "$f"; done
    seed '\x01' "$seeds"/mot/det.txt
    for f in "$src"/tests/eval/data/trackeval_ties/*_tracks.txt; do seed '\x02' "$f"; done
    seed '\x03' "$seeds"/mot/seqinfo.ini
    seed '\x04' "$seeds"/mot/metadata.csv
    ;;
  *) echo "smoke.sh: unknown kind $kind" >&2; exit 2 ;;
esac
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
cd "$work"
exec "$fuzzer" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 "$corpus"
