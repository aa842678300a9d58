#!/usr/bin/env bash
# The beta0 study: the robot sweep of beta0 in the idealised model (10 repetitions) and in the twin
# (10 repetitions of 60 simulated minutes), six ablations of the twin (5 repetitions each), the twin
# with the perception fitted to the shared detector model (10 repetitions), the twin with the
# controller's step-forward fix of the back-stop deadlock (10 repetitions, the twin's seeds), then
# the report (beta0_report.md with its plot, in this directory). About 50 min on 2 cores (56 min
# here with other work beside it).
# grip.toml and light.toml are kept but not run: at 4 repetitions they gave the twin's runs exactly.
# Usage: studies/beta0_report/run.sh [path/to/vswarm-twin]
set -euo pipefail
cd "$(dirname "$0")/../.."
here=studies/beta0_report
twin="${1:-target/release/vswarm-twin}"
ablations=(no_motor_lag no_robot_avoidance no_avoidance fast_vision latency lens_fov)
for study in abm twin fixed_controller "${ablations[@]}" fitted_perception; do
    "$twin" sweep "$here/$study.toml"
done
args=()
for a in "${ablations[@]}"; do
    args+=(--ablation "${a//_/ }=$here/$a")
done
args+=(--ablation "fixed controller (step-forward)=$here/fixed_controller")
"$twin" report --idealised "$here/abm" --twin "$here/twin" "${args[@]}" \
    --perception "fitted to the shared detector=$here/fitted_perception" \
    --out "$here/beta0_report.md"
