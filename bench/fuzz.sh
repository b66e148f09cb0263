#!/usr/bin/env bash
# Fuzzes the scene parser, the OBJ path, the suite parser and the user-shader translation
# layer for a bounded time each
# (default 60 s):
# `bash bench/fuzz.sh [SECONDS]`. Needs cargo-fuzz (`cargo install cargo-fuzz`); on a
# stable toolchain it runs without a sanitizer (RUSTC_BOOTSTRAP lets cargo-fuzz pass its
# flags). Crashes land in fuzz/artifacts/<target>/; keep each as a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
for target in scene obj suite shader; do
    RUSTC_BOOTSTRAP=1 cargo fuzz run --sanitizer none -O --fuzz-dir fuzz "$target" "fuzz/corpus/$target" \
        -- -max_total_time="$seconds"
done
