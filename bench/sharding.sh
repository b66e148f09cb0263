#!/usr/bin/env bash
# The overhead of sharding: a suite (default: the default suite) run once, then as N shards
# (default 4) one after another plus their merge, in alternating rounds (this machine's
# speed drifts between minutes, so each round gives its own ratio). Prints per round both
# wall times, the longest shard plus the merge (the study's time on N machines) and the
# ratios, and checks the merged summary.json equals the one run's byte for byte.
# Usage: bench/sharding.sh [ROUNDS] [SHARDS] [SUITE]   (defaults 2, 4, default)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-2}
shards=${2:-4}
suite=${3:-default}
command -v bc >/dev/null || { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y bc; }
cargo build --release --quiet
bin=./target/release/shading-study
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
for round in $(seq "$rounds"); do
    rm -rf "$work"/*
    start=$(now)
    "$bin" run --suite "$suite" --quiet --out "$work/whole"
    whole=$(echo "$(now) - $start" | bc)
    start=$(now)
    longest=0
    for i in $(seq "$shards"); do
        t=$(now)
        "$bin" run --suite "$suite" --quiet --shard "$i/$shards" --out "$work/shard-$i"
        took=$(echo "$(now) - $t" | bc)
        longest=$(echo "if ($took > $longest) $took else $longest" | bc)
    done
    t=$(now)
    "$bin" merge --quiet "$work"/shard-* --out "$work/merged"
    merge=$(echo "$(now) - $t" | bc)
    sharded=$(echo "$(now) - $start" | bc)
    cmp "$work/whole/summary.json" "$work/merged/summary.json"
    printf 'round %s: one run %.1f s; %s shards in turn + merge %.1f s (%.3f×); merge %.1f s; longest shard + merge %.1f s (%.2f× faster than one run)\n' \
        "$round" "$whole" "$shards" "$sharded" "$(echo "$sharded / $whole" | bc -l)" "$merge" \
        "$(echo "$longest + $merge" | bc)" "$(echo "$whole / ($longest + $merge)" | bc -l)"
done
echo "merged summary.json equals one run's in every round"
