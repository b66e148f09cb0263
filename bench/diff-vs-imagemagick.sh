#!/usr/bin/env bash
# Times `shading-study diff` against ImageMagick's `compare -metric RMSE` on the same two
# 2048 × 2048 PNGs (the exercise scene rendered both ways) and prints the speed ratio.
# This machine is shared and its speed drifts by tens of percent within a minute, so the
# two commands are timed in alternating hyperfine rounds and each round gives a ratio; the
# median ratio is the figure. Installs imagemagick and hyperfine from Debian when missing.
# Usage: bench/diff-vs-imagemagick.sh [ROUNDS] (default 5)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}

if ! command -v compare >/dev/null || ! command -v hyperfine >/dev/null; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y imagemagick hyperfine
fi
cargo build --release --quiet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo '{"image": {"width": 2048, "height": 2048}}' > "$work/scene.json"
./target/release/shading-study render --scene "$work/scene.json" --out "$work" 2>/dev/null

study="./target/release/shading-study diff --reference $work/phong.png --test $work/gouraud.png --out $work/diff"
for round in $(seq "$rounds"); do
    # compare exits 1 when the images differ, as they do: -i accepts that.
    hyperfine -N -i --warmup 1 --runs 5 --export-json "$work/round-$round.json" \
        -n "shading-study diff" "$study" \
        -n "compare -metric RMSE" "compare -metric RMSE $work/phong.png $work/gouraud.png $work/im-diff.png" \
        >/dev/null 2>&1
done
# FLIP on request: one round is enough to show its cost.
hyperfine -N --warmup 1 --runs 3 --export-json "$work/flip.json" -n "shading-study diff --flip" "$study --flip" \
    >/dev/null 2>&1
python3 - "$work" "$rounds" <<'PY'
import json, statistics, sys
work, rounds = sys.argv[1], int(sys.argv[2])
medians = lambda path: {r["command"]: r["median"] for r in json.load(open(path))["results"]}
ratios, ours, peers = [], [], []
for k in range(1, rounds + 1):
    m = medians(f"{work}/round-{k}.json")
    ours.append(m["shading-study diff"]); peers.append(m["compare -metric RMSE"])
    ratios.append(peers[-1] / ours[-1])
    print(f"round {k}: shading-study diff {ours[-1] * 1000:6.1f} ms, compare {peers[-1] * 1000:6.1f} ms: {ratios[-1]:.2f}x")
flip = medians(f"{work}/flip.json")["shading-study diff --flip"]
print(f"shading-study diff:        median {statistics.median(ours) * 1000:6.1f} ms")
print(f"compare -metric RMSE:      median {statistics.median(peers) * 1000:6.1f} ms")
print(f"shading-study diff --flip: median {flip * 1000:6.1f} ms ({statistics.median(peers) / flip:.2f}x compare's speed)")
print(f"median ratio: shading-study diff is {statistics.median(ratios):.2f}x faster than compare (target: 3x)")
PY
