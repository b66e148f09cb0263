#!/usr/bin/env bash
# Runs the default suite three times in a row with one release binary and checks that its
# answers (the configurations chosen) are the same each time; prints the run-to-run
# spread of the median and of the minimum GPU time. Exit 1 when an answer changed.
#
#   bash bench/reproducible.sh [RUNS] [SUITE]     (about 45 s per default run here)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
# KEEP=DIR keeps the runs' outputs there.
if [ -n "${KEEP:-}" ]; then
    out=$KEEP
    mkdir -p "$out"
else
    out=$(mktemp -d)
    trap 'rm -rf "$out"' EXIT
fi
python3 bench/reproducible.py target/release/shading-study "$out" "${1:-3}" "${2:-default}"
