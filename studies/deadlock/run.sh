#!/usr/bin/env bash
# The back-stop deadlock studies: the default runs of seeds 0-9 with their faults, the deadlock
# across alpha0 x beta0, its sensitivity to the wall's and the robots' IR reflectivity and to the
# IR noise, and the three controllers (onboard, pass-forward, step-forward) at the paper's robot
# points of beta0 and of alpha0; then the Markdown tables of docs/findings.md, also written to
# studies/deadlock/deadlock.md. About 12 min on 2 cores.
# Usage: studies/deadlock/run.sh [path/to/vswarm-twin] [output directory, default studies/deadlock/out]
set -euo pipefail
cd "$(dirname "$0")/../.."
here=studies/deadlock
twin="${1:-target/release/vswarm-twin}"
out="${2:-$here/out}"
mkdir -p "$out/default_runs"
for seed in 0 1 2 3 4 5 6 7 8 9; do
    "$twin" run --seed "$seed" --no-record --json > "$out/default_runs/seed$seed.json" &
    if (( $(jobs -r | wc -l) >= $(nproc) )); then wait -n; fi
done
wait
for study in alpha0_beta0 wall_reflectivity ir_noise robot_reflectivity \
             fix_onboard fix_pass_forward fix_step_forward \
             fix_onboard_alpha0 fix_pass_forward_alpha0 fix_step_forward_alpha0; do
    name=$(sed -n 's/^name = "\(.*\)"/\1/p' "$here/$study.toml")
    "$twin" sweep "$here/$study.toml" --out "$out/$name" --no-progress
done
python3 "$here/summarise.py" "$out" | tee "$here/deadlock.md"
