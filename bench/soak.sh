#!/usr/bin/env bash
# The whole test suite N times under load, each time with an empty Mesa shader cache, and
# the failures counted by test name: what finds a flaky test before CI does.
# Load: more test threads than cores (THREADS, default 8 on this 2-core machine), so passes
# that are timed run beside others, as on a busy CI machine.
# Usage: bench/soak.sh [N=20] [THREADS=8]   (WGPU_BACKEND=gl for OpenGL)
# Prints one line per run and a table of failures; exits 1 if any run failed.
set -uo pipefail
cd "$(dirname "$0")/.."
runs=${1:-20}
threads=${2:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo test --no-run --quiet 2>"$work/build" || { cat "$work/build"; exit 2; }
failed_runs=0
for run in $(seq 1 "$runs"); do
    # A fresh, empty cache every run: shaders are compiled again, as on a new machine.
    rm -rf "$work/cache" && mkdir "$work/cache"
    start=$(date +%s)
    MESA_SHADER_CACHE_DIR="$work/cache" cargo test --quiet -- --test-threads="$threads" >"$work/run-$run.log" 2>&1
    status=$?
    grep -E '^test .* \.\.\. FAILED$' "$work/run-$run.log" | sed -E 's/^test (.*) \.\.\. FAILED$/\1/' >>"$work/failures"
    passed=$(grep -Eo '[0-9]+ passed' "$work/run-$run.log" | awk '{ s += $1 } END { print s + 0 }')
    failed=$(grep -Eo '[0-9]+ failed' "$work/run-$run.log" | awk '{ s += $1 } END { print s + 0 }')
    echo "run $run/$runs: exit $status, $passed passed, $failed failed, $(( $(date +%s) - start )) s"
    if [ "$status" -ne 0 ]; then
        failed_runs=$((failed_runs + 1))
        cp "$work/run-$run.log" "soak-run-$run.log"
        echo "  its output: soak-run-$run.log"
    fi
done
echo "== $runs runs, $threads test threads on $(nproc) cores, empty shader cache each run: $failed_runs failed"
if [ -s "$work/failures" ]; then
    echo "failures by test:"
    sort "$work/failures" | uniq -c | sort -rn
fi
[ "$failed_runs" -eq 0 ]
