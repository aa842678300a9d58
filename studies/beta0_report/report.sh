#!/usr/bin/env bash
# The beta0 report from the studies' committed results.csv files, in seconds: beta0_report.md,
# beta0_report.json and the plot, in this directory. run.sh runs the sweeps first.
# Usage: studies/beta0_report/report.sh [path/to/vswarm-twin]
set -euo pipefail
cd "$(dirname "$0")/../.."
here=studies/beta0_report
twin="${1:-target/release/vswarm-twin}"
args=()
args+=(--ablation "no robot-robot IR avoidance=$here/no_robot_avoidance")
args+=(--ablation "fixed controller (step-forward)=$here/fixed_controller")
"$twin" report --idealised "$here/abm" --twin "$here/twin" "${args[@]}" \
    --perception "exact=$here/exact_perception" \
    --perception "fitted to the shared detector=$here/fitted_perception" \
    --ladder "$here/ladder.toml" \
    --alpha0-idealised "$here/alpha0_abm" --alpha0-twin "$here/alpha0_twin" \
    --out "$here/beta0_report.md" --json "$here/beta0_report.json" > /dev/null
echo "$here/beta0_report.md, beta0_report.json"
