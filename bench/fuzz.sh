#!/usr/bin/env bash
# Fuzzes the scene parser, the OBJ path, the suite parser, the user-shader translation
# layer and the glTF reader (GLB and JSON with data: buffers) for a bounded time each
# (default 60 s), with libFuzzer's limits of 10 s an input and 2 GiB of memory:
# `bash bench/fuzz.sh [SECONDS] [TARGET...]` (targets: scene obj suite shader gltf). Needs cargo-fuzz (`cargo install cargo-fuzz`); on a
# stable toolchain it runs without a sanitizer (RUSTC_BOOTSTRAP lets cargo-fuzz pass its
# flags). Crashes land in fuzz/artifacts/<target>/; keep each as a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scene obj suite shader gltf)
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
for target in "${targets[@]}"; do
    RUSTC_BOOTSTRAP=1 cargo fuzz run --sanitizer none -O --fuzz-dir fuzz "$target" "fuzz/corpus/$target" \
        -- -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048
done
