#!/usr/bin/env bash
# The beta0 report: the robots' beta0 sweep in the idealised model (100 repetitions, log-spaced
# grid reaching below 0.1) and in the twin (30 repetitions of 30 simulated minutes), the embodiment
# ladder's rungs (the idealised model with the robots' timing, then also their kinematics, 30
# repetitions each; the twin with ideal turning, 30; without robot-robot IR avoidance and with
# exact perception, 10 each), the twin with the step-forward fix of the back-stop deadlock (10),
# the twin with the perception fitted to the shared detector (6), and the alpha0 sweep at
# beta0 = 1.25 in both models (50 and 10); issue 38's studies: the dose-response (the turn rate
# times k = 1/4 and 1/17 in the idealised model and the ideal-turning twin, 30 and 20-30), the
# idealised model's kinematics rung taken apart (30 each), the twin's rungs between ideal turning
# and the onboard mapping (30 each), the step-forward fix beside the twin and ideal turning
# (30 and 20) and the focused studies of the screen's strongest factors (the inner wall's IR
# reflectivity at 0.3, 0.5 and 0.9, the IR threshold at 1500 and 2500, the motor lag at 0.05 and
# 0.3 s; 30 each); then report.sh (beta0_report.md, beta0_report.json and
# the plot, in this directory) from the studies' results.csv files. Every twin study shares the
# twin's paired seeds. The five older ablations (no_motor_lag.toml ...) are not run.
# Time on 2 cores: about 55 min for the first eleven studies, about 65 min more for issue 38's
# first ten and about 100 min for its seven focused studies (the sum of the studies' times, each
# in studies/README.md).
# More repetitions: `vswarm-twin sweep STUDY.toml --target-ci WIDTH --max-repetitions N`, or on a
# cluster `--emit-slurm DIR` per study (studies/README.md).
# Usage: studies/beta0_report/run.sh [path/to/vswarm-twin]
set -euo pipefail
cd "$(dirname "$0")/../.."
here=studies/beta0_report
twin="${1:-target/release/vswarm-twin}"
studies=(abm abm_timing abm_kinematics alpha0_abm twin ideal_turning no_robot_avoidance
    exact_perception fixed_controller fitted_perception alpha0_twin
    abm_k4 abm_k17 abm_timing_k17 abm_kinematics_k17 abm_kinematics_unsaturated
    ideal_turning_k17 ideal_turning_proportional unsaturated ideal_turning_k4 ideal_turning_fixed
    wall_ir_03 wall_ir_05 wall_ir_09 threshold_1500 threshold_2500 motor_lag_005 motor_lag_03)
if [ "${SKIP_SWEEPS:-}" != 1 ]; then
    for study in "${studies[@]}"; do
        "$twin" sweep --no-progress "$here/$study.toml"
    done
fi
"$here/report.sh" "$twin"
