#!/usr/bin/env bash
# Peak memory per pixel of a one-case suite of the exercise scene at each side given
# (default 4096 and 8192): the maximum resident set (`/usr/bin/time -v`) over the pixels,
# against the 64 bytes a pixel the study is held to. With PEER, another build of the binary
# (e.g. the previous commit's) runs the same suites in the same session, and each line
# gives the ratio of this build's peak to the peer's.
# Usage: bench/memory.sh [PEER_BINARY] [SIDE…]
set -euo pipefail
cd "$(dirname "$0")/.."
peer=${1:-}
shift || true
sides=("${@:-4096 8192}")
read -r -a sides <<<"${sides[*]}"
command -v /usr/bin/time >/dev/null || { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y time; }
cargo build --release --quiet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Peak resident bytes and wall seconds of a run of binary $1 on the suite $2.
peak() {
    rm -rf "$work/out"
    /usr/bin/time -f '%M %e' -o "$work/time" "$1" run --suite "$2" --quiet --out "$work/out"
    read -r kib seconds <"$work/time"
    echo "$((kib * 1024)) $seconds"
}
for side in "${sides[@]}"; do
    suite="$work/suite-$side.json"
    echo "{ \"sweeps\": [{ \"name\": \"big\", \"scene\": { \"image\": { \"width\": $side, \"height\": $side } } }] }" >"$suite"
    pixels=$((side * side))
    read -r bytes seconds < <(peak ./target/release/shading-study "$suite")
    line=$(awk -v b="$bytes" -v p="$pixels" -v s="$seconds" -v side="$side" \
        'BEGIN { printf "%d²: %.0f MB, %.1f B/px (target ≤ 64), %.1f s", side, b / 1e6, b / p, s }')
    if [ -n "$peer" ]; then
        read -r peer_bytes peer_seconds < <(peak "$peer" "$suite")
        line+=$(awk -v b="$bytes" -v q="$peer_bytes" -v p="$pixels" -v s="$peer_seconds" \
            'BEGIN { printf "; peer %.0f MB, %.1f B/px, %.1f s: %.2f× its peak", q / 1e6, q / p, s, b / q }')
    fi
    echo "$line"
done
