#!/usr/bin/env bash
# The screen of what the twin's beta0 response depends on (screen.toml): 19 factors at both ends of
# their ranges, 10 paired repetitions of 30 simulated minutes, 1950 runs, about 55 min on 2 cores.
# Writes studies/beta0_screen/screen/: results.csv, aggregate.csv, screen.md and screen.json. An
# interrupted run resumes where it stopped; on a cluster use
# `vswarm-twin sweep studies/beta0_screen/screen.toml --emit-slurm DIR --shards 64` instead.
# Usage: studies/beta0_screen/run.sh [path/to/vswarm-twin]
set -euo pipefail
cd "$(dirname "$0")/../.."
twin="${1:-target/release/vswarm-twin}"
"$twin" sweep --no-progress studies/beta0_screen/screen.toml
echo "studies/beta0_screen/screen/screen.md"
