#!/usr/bin/env bash
# The perception validation: the same ten seeds (starts) for 2 simulated minutes with the real
# detector on rendered frames (render+detector, the reference) and with the oracle under each
# perception model (exact, estimated, the shipped fitted model); then the fitted oracle against the
# detector on 5000 fresh frames, and the report (perception_validation.md, in this directory).
# About 25 min on 2 cores, nearly all of it the render+detector runs.
# Usage: studies/perception_validation/run.sh [path/to/vswarm-twin]
set -euo pipefail
cd "$(dirname "$0")/../.."
here=studies/perception_validation
twin="${1:-target/release/vswarm-twin}"
fitted=robot_models/perception/thymio_ssd_fitted.toml

# runs LABEL ARGS...: each seed's `run --json` report into runs/LABEL/SEED.json (a seed already
# there is kept, so an interrupted study resumes), then all ten into runs/LABEL.json.
runs() {
    local label=$1
    shift
    mkdir -p "$here/runs/$label"
    for seed in $(seq 1 10); do
        local out="$here/runs/$label/$seed.json"
        if [[ ! -s "$out" ]]; then
            "$twin" run --duration 120 --transient 30 --seed "$seed" --no-record --json "$@" >"$out.partial"
            mv "$out.partial" "$out"
        fi
    done
    for seed in $(seq 1 10); do cat "$here/runs/$label/$seed.json"; done >"$here/runs/$label.json"
}

runs exact --perception exact
runs estimated --perception estimated
runs fitted --perception "$fitted"
runs render_detector --vision render+detector
if [[ ! -s "$here/check.json" ]]; then
    "$twin" perception-check "$fitted" --scenes 5000 --seed 1 --json >"$here/check.json.partial"
    mv "$here/check.json.partial" "$here/check.json"
fi
"$twin" perception-report \
    --reference "render+detector=$here/runs/render_detector.json" \
    --source "exact=$here/runs/exact.json" \
    --source "estimated=$here/runs/estimated.json" \
    --source "fitted=$here/runs/fitted.json" \
    --check "$here/check.json" \
    --out "$here/perception_validation.md"
