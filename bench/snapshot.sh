#!/usr/bin/env bash
# Writes every deterministic output of one build into DIR: the quick and default suites,
# the exercise refinement, the still life's plan and the stability probe. With bench/same-outputs.sh it shows
# that a change which should not move any number (a refactor) moves none.
#
#   bash bench/snapshot.sh DIR [BINARY]     (BINARY defaults to target/release/shading-study)
set -euo pipefail
dir=${1:?usage: bench/snapshot.sh DIR [BINARY]}
bin=${2:-target/release/shading-study}
mkdir -p "$dir"
# A run whose budget fails some configuration exits 1; its files are still complete.
"$bin" run --suite quick --out "$dir/quick" --quiet --repetitions 2 || [ -f "$dir/quick/summary.json" ]
"$bin" run --suite default --out "$dir/default" --quiet || [ -f "$dir/default/summary.json" ]
"$bin" refine --scene assets/scenes/exercise.json --out "$dir/refine" --quiet || [ -f "$dir/refine/refine.json" ]
"$bin" plan --scene assets/scenes/still-life.json --out "$dir/plan" --quiet || [ -f "$dir/plan/plan.json" ]
"$bin" stability --out "$dir/stability.json" >/dev/null
