#!/usr/bin/env bash
# The twin at points of the paper's robot sweeps: `run` with oracle vision, 10 simulated minutes,
# metrics over the second half, seeds 0-5; prints the README's Markdown table.
# Usage: studies/robot_points/run.sh [path/to/vswarm-twin] [extra run arguments...]
# Takes about 40 s here (2 cores).
set -euo pipefail
cd "$(dirname "$0")/../.."
twin="${1:-target/release/vswarm-twin}"
shift || true
points=("0.9 0" "0.9 0.25" "0.9 0.75" "0.9 1.25" "0.9 1.75" "0.9 2.5" "0.9 4"
        "0.25 1.25" "0.5 1.25" "1.25 1.25" "2 1.25")
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
jobs=0
for point in "${points[@]}"; do
    read -r a b <<<"$point"
    for seed in 0 1 2 3 4 5; do
        "$twin" run --alpha0 "$a" --beta0 "$b" --seed "$seed" --duration 600 --no-record --json \
            "$@" > "$out/${a}_${b}_${seed}.json" &
        jobs=$((jobs + 1))
        if (( jobs >= $(nproc) )); then
            wait -n
            jobs=$((jobs - 1))
        fi
    done
done
wait
python3 - "$out" "${points[@]}" <<'PY'
import json, statistics, sys
out, points = sys.argv[1], sys.argv[2:]
print("| alpha0 | beta0 | P (6 seeds) | best P | P without wall avoidance | largest cluster | R_o^exp (%) | mean distance |")
print("|---|---|---|---|---|---|---|---|")
for point in points:
    a, b = point.split()
    runs = [json.load(open(f"{out}/{a}_{b}_{s}.json")) for s in range(6)]
    p = [r["polarization"]["mean"] for r in runs]
    pw = [r["without_wall_avoidance"]["polarization"]["mean"] for r in runs if r["without_wall_avoidance"]]
    mean = lambda key: statistics.mean(r[key]["mean"] for r in runs)
    print(f"| {a} | {b} | {statistics.mean(p):.2f} +- {statistics.stdev(p):.2f} | {max(p):.2f} | "
          f"{statistics.mean(pw):.2f} | {mean('largest_cluster'):.2f} | {mean('overlap_percent'):.2f} | "
          f"{mean('mean_distance'):.2f} m |")
PY
