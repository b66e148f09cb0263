#!/usr/bin/env bash
# Times `shading-study diff` against ImageMagick's `compare -metric RMSE` on the same two
# 2048 × 2048 PNGs (the exercise scene rendered both ways), in one hyperfine run, and
# prints the ratio. Installs imagemagick and hyperfine from Debian when missing.
set -euo pipefail
cd "$(dirname "$0")/.."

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
hyperfine --warmup 2 --runs 10 --export-json "$work/times.json" \
    -n "shading-study diff --no-flip" "$study --no-flip" \
    -n "shading-study diff (with FLIP)" "$study" \
    -n "compare -metric RMSE" "compare -metric RMSE $work/phong.png $work/gouraud.png $work/im-diff.png || true"
python3 - "$work/times.json" <<'PY'
import json, sys
results = {r["command"]: r["median"] for r in json.load(open(sys.argv[1]))["results"]}
peer = results["compare -metric RMSE"]
for name, median in results.items():
    print(f"{name:32s} median {median * 1000:7.1f} ms   {peer / median:5.2f}x ImageMagick's speed")
PY
