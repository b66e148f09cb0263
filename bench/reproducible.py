#!/usr/bin/env python3
"""Runs a suite several times with one binary and checks that its answers do not change.

Prints, per answer, the configurations chosen in each run and what decided them; then the
run-to-run spread of the median and of the minimum GPU time, over the finalists' passes
(measured in every run) and over every case's first measurement, and which is steadier.
Exit 0 when every run chose the same configurations, 1 otherwise.

    python3 bench/reproducible.py BINARY OUT_DIR [RUNS] [SUITE]
"""
import json
import statistics
import subprocess
import sys
from pathlib import Path


def run(binary, out, suite):
    subprocess.run([binary, "run", "--suite", suite, "--out", str(out), "--quiet"], check=False)
    return json.loads((out / "timings.json").read_text())


def chosen(answer):
    return tuple((c["case"], c["model"]) for c in answer["chosen"])


def spread(values):
    """Run-to-run spread: range over mean."""
    mean = statistics.mean(values)
    return (max(values) - min(values)) / mean if mean > 0 else 0.0


def spreads(runs, passes_of):
    """Per pass present in every run, the spread of its median and of its minimum."""
    keyed = [dict(passes_of(r)) for r in runs]
    common = set(keyed[0]).intersection(*keyed[1:])
    out = {"median": [], "min": []}
    for key in sorted(common):
        timings = [k[key] for k in keyed]
        if any(t is None for t in timings):
            continue
        for stat in out:
            out[stat].append(spread([t[stat] for t in timings]))
    return out


def finalist_passes(timings):
    for f in timings["finalists"]:
        for p in f["passes"]:
            yield (f["sweep"], f["series_value"], f["value"], p["case"], p["model"]), p["gpu_time_ms"]


def first_passes(timings):
    for c in timings["cases"]:
        for p in c["passes"]:
            yield (c["id"], p["model"]), p["gpu_time_ms"]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    binary, out = sys.argv[1], Path(sys.argv[2])
    count = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    suite = sys.argv[4] if len(sys.argv) > 4 else "default"
    runs = []
    for k in range(count):
        print(f"run {k + 1} of {count} …", file=sys.stderr)
        runs.append(run(binary, out / f"run-{k + 1}", suite))
    same = True
    print(f"answers of {count} runs of suite {suite}:")
    for k, answer in enumerate(runs[0]["answers"]):
        name = answer["sweep"] + ("" if answer["series_value"] is None else f" (series {answer['series_value']:g})")
        picks = [chosen(r["answers"][k]) for r in runs]
        decided = sorted({c["decided_by"] for r in runs for c in r["answers"][k]["chosen"]})
        agree = all(p == picks[0] for p in picks)
        same &= agree
        shown = "; ".join(f"{case.split('/')[-1]} {model}" for case, model in picks[0])
        print(f"  {'same' if agree else 'DIFFERS'}  {name}: {shown}  [decided by {', '.join(decided)}]")
        if not agree:
            for r, p in enumerate(picks):
                print(f"           run {r + 1}: " + "; ".join(f"{c.split('/')[-1]} {m}" for c, m in p))
    print("run-to-run spread of GPU time (range over mean; median over passes, and the largest):")
    verdicts = []
    for label, of in (("finalists, interleaved", finalist_passes), ("every case, first measurement", first_passes)):
        s = spreads(runs, of)
        if not s["median"]:
            print(f"  {label}: no pass measured in every run")
            continue
        med = {stat: statistics.median(v) for stat, v in s.items()}
        top = {stat: max(v) for stat, v in s.items()}
        steadier = min(med, key=med.get)
        verdicts.append(steadier)
        print(
            f"  {label} ({len(s['median'])} passes): median {100 * med['median']:.0f} % (max {100 * top['median']:.0f} %), "
            f"minimum {100 * med['min']:.0f} % (max {100 * top['min']:.0f} %): steadier: {steadier}"
        )
    print("answers: " + ("the same in every run" if same else "CHANGED between runs"))
    sys.exit(0 if same else 1)


if __name__ == "__main__":
    main()
