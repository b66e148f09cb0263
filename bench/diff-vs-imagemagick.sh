#!/usr/bin/env bash
# `shading-study diff`'s time budget beside its peers, on the exercise scene rendered both
# ways at each side given (default 2048 and 4096):
#   - its stages in one process (cargo bench --bench diff_stages): reading, decoding both
#     inputs (the floor any comparison pays), the kernel, the composite's panels, drawing,
#     encoding each picture, and the whole diff; on the renders as the study writes them
#     and as ImageMagick writes them (whose decoding is slower);
#   - the command against ImageMagick's `compare -metric RMSE` (hyperfine, alternating
#     rounds: this machine's speed drifts within a minute, so each round gives a ratio and
#     the median ratio is the figure), and each one's peak memory per pixel;
#   - `diff --flip` against the official FLIP (NVIDIA's `flip` from the flip-evaluator
#     package), on the renders and on a worst case where every pixel differs (the render
#     with noise added), since `diff` computes FLIP only where the two images differ.
# Then the default study's wall time and per-stage times (timings.json).
# Installs imagemagick, hyperfine and time from Debian and flip-evaluator into a virtual
# environment under target/ when missing.
# Usage: bench/diff-vs-imagemagick.sh [ROUNDS] [SIDE...]   (default 5 rounds; 2048 4096)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
shift || true
sides=("$@")
[ ${#sides[@]} -gt 0 ] || sides=(2048 4096)

if ! command -v compare >/dev/null || ! command -v hyperfine >/dev/null || [ ! -x /usr/bin/time ]; then
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q imagemagick hyperfine time python3-venv >/dev/null
fi
venv=target/flip-venv
if [ ! -x "$venv/bin/flip" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q flip-evaluator
fi
flip=$PWD/$venv/bin/flip
cargo build --release --quiet
stages=$(cargo bench --bench diff_stages --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json,sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "diff_stages" and m.get("executable"):
        print(m["executable"])')
study=$PWD/target/release/shading-study
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Peak resident bytes of a command, per pixel of a side × side image.
per_pixel() {
    local side=$1
    shift
    /usr/bin/time -f '%M' -o "$work/peak" "$@" >/dev/null 2>&1 || true
    # time writes a line before the figure when the command exits non-zero (compare does).
    awk -v k="$(tail -n 1 "$work/peak")" -v p="$((side * side))" 'BEGIN { printf "%.1f", k * 1024 / p }'
}

for side in "${sides[@]}"; do
    dir=$work/$side
    mkdir -p "$dir"
    echo "{\"image\": {\"width\": $side, \"height\": $side}}" >"$dir/scene.json"
    "$study" render --scene "$dir/scene.json" --out "$dir" 2>/dev/null
    ref=$dir/phong.png test=$dir/gouraud.png
    echo "== $side × $side: the exercise scene, Phong (reference) and Gouraud (test)"
    "$stages" "$ref" "$test" 7 | sed 's/^/  /'
    # The floor depends on how the inputs were written: the study's renders (fdeflate, Up
    # filter) decode several times faster than what most tools write. The same images as
    # ImageMagick writes them by default (zlib, adaptive filters):
    convert "$ref" "PNG24:$dir/phong-im.png"
    convert "$test" "PNG24:$dir/gouraud-im.png"
    echo "  the same images as ImageMagick writes them:"
    "$stages" "$dir/phong-im.png" "$dir/gouraud-im.png" 7 | sed 's/^/    /'

    ours="$study diff --reference $ref --test $test --out $dir/diff"
    peer="compare -metric RMSE $ref $test $dir/im-diff.png"
    for round in $(seq "$rounds"); do
        # compare exits 1 when the images differ, as they do: -i accepts that.
        hyperfine -N -i --warmup 1 --runs 5 --export-json "$dir/round-$round.json" \
            -n diff "$ours" -n compare "$peer" -n "diff --pictures never" "$ours --pictures never" >/dev/null 2>&1
    done
    # The worst case for FLIP: noise added to every pixel of the test (up to 25 levels).
    convert -size "${side}x$side" xc: +noise Random -evaluate multiply 0.1 "$dir/noise.png"
    convert "$test" "$dir/noise.png" -compose Plus -composite "$dir/noisy.png"
    same=$(compare -metric AE "$test" "$dir/noisy.png" null: 2>&1 || true)
    echo "  the noisy test differs from the test in $(awk -v s="$same" -v p="$((side * side))" 'BEGIN { printf "%.1f", 100 * s / p }') % of its pixels"
    hyperfine -N -i --warmup 1 --runs 3 --export-json "$dir/flip.json" \
        -n "diff --flip" "$ours --flip" -n flip "$flip -r $ref -t $test -d $dir/flip-out" \
        -n "diff --flip, noisy" "$study diff --flip --reference $ref --test $dir/noisy.png --out $dir/noisy-diff" \
        -n "flip, noisy" "$flip -r $ref -t $dir/noisy.png -d $dir/flip-out" >/dev/null 2>&1
    peaks="$(per_pixel "$side" $ours) $(per_pixel "$side" $peer) $(per_pixel "$side" $ours --flip) $(per_pixel "$side" "$flip" -r "$ref" -t "$test" -d "$dir/flip-out")"
    python3 - "$dir" "$rounds" $peaks <<'PY'
import json, statistics, sys
dir, rounds = sys.argv[1], int(sys.argv[2])
peak_diff, peak_compare, peak_flip_ours, peak_flip = sys.argv[3:7]
medians = lambda path: {r["command"]: r["median"] for r in json.load(open(path))["results"]}
ratios, ours, peers, bare = [], [], [], []
for k in range(1, rounds + 1):
    m = medians(f"{dir}/round-{k}.json")
    ours.append(m["diff"]); peers.append(m["compare"]); bare.append(m["diff --pictures never"])
    ratios.append(peers[-1] / ours[-1])
    print(f"  round {k}: diff {ours[-1] * 1000:7.1f} ms, compare {peers[-1] * 1000:7.1f} ms: {ratios[-1]:.2f}x")
f = medians(f"{dir}/flip.json")
print(f"  diff:                 median {statistics.median(ours) * 1000:7.1f} ms, peak {peak_diff} B/px (target <= 64)")
print(f"  compare -metric RMSE: median {statistics.median(peers) * 1000:7.1f} ms, peak {peak_compare} B/px")
print(f"  median ratio: diff is {statistics.median(ratios):.2f}x faster than compare (target: 3.5x)")
print(f"  diff --pictures never (diff.json alone): median {statistics.median(bare) * 1000:7.1f} ms, "
      f"{statistics.median([p / b for p, b in zip(peers, bare)]):.2f}x faster than compare")
print(f"  diff --flip {f['diff --flip'] * 1000:7.1f} ms (peak {peak_flip_ours} B/px), official flip "
      f"{f['flip'] * 1000:7.1f} ms (peak {peak_flip} B/px): {f['flip'] / f['diff --flip']:.2f}x (target: 3.5x)")
print(f"  every pixel differing: diff --flip {f['diff --flip, noisy'] * 1000:7.1f} ms, official flip "
      f"{f['flip, noisy'] * 1000:7.1f} ms: {f['flip, noisy'] / f['diff --flip, noisy']:.2f}x")
PY
done

echo "== the default study (cargo run --release): wall time and its stages"
/usr/bin/time -f '%e %M' -o "$work/study-time" "$study" run --quiet --out "$work/study" >/dev/null 2>&1
read -r seconds kib <"$work/study-time"
python3 - "$work/study/timings.json" "$seconds" "$kib" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
print(f"  wall {float(sys.argv[2]):.1f} s (target: under 60 s), peak {int(sys.argv[3]) / 1024:.0f} MB; "
      f"the suite {t['wall_ms'] / 1000:.1f} s")
print("  stage totals over the cases (stages of different cases overlap in time):")
for stage, ms in t["stages"].items():
    if isinstance(ms, (int, float)):
        print(f"    {stage:<24} {ms / 1000:7.2f} s")
PY
