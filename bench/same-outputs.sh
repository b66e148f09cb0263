#!/usr/bin/env bash
# Compares two snapshots (bench/snapshot.sh) byte for byte: every summary.json,
# refine.json, plan.json, diff.json and stability.json of BEFORE must exist in AFTER with the same
# bytes, and AFTER must have no such file BEFORE lacks. Exit 0 when all are equal.
#
#   bash bench/same-outputs.sh BEFORE AFTER
set -euo pipefail
before=${1:?usage: bench/same-outputs.sh BEFORE AFTER}
after=${2:?usage: bench/same-outputs.sh BEFORE AFTER}
list() { (cd "$1" && find . -type f \( -name summary.json -o -name refine.json -o -name plan.json -o -name diff.json -o -name stability.json \) | sort); }
differ=0
if ! cmp -s <(list "$before") <(list "$after"); then
    echo "the two snapshots hold different files:"
    diff <(list "$before") <(list "$after") || true
    differ=1
fi
count=0
while read -r file; do
    count=$((count + 1))
    if [ -f "$after/$file" ] && ! cmp -s "$before/$file" "$after/$file"; then
        echo "differs: $file"
        differ=1
    fi
done < <(list "$before")
echo "$count files compared"
[ "$differ" = 0 ] && echo "all identical"
exit "$differ"
