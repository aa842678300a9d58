"""Markdown tables of the deadlock studies (run.sh runs them first).

Means over repetitions come with 95 % t-intervals (the t quantile by the Cornish-Fisher
expansion, within 0.005 of the exact one from 5 degrees of freedom); the fix studies share their
seeds per cell and repetition, so their differences are paired.
Usage: python3 summarise.py DIR (the directory holding the studies' output directories), or
python3 summarise.py --self-test (the interval's coverage on synthetic data with a known mean).
"""

import csv
import json
import math
import statistics
import sys
from pathlib import Path

Z = statistics.NormalDist().inv_cdf(0.975)


def t_quantile(df):
    z = Z
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def interval(values):
    values = [v for v in values if not math.isnan(v)]
    n = len(values)
    mean = statistics.fmean(values)
    if n < 2:
        return mean, mean, mean
    half = t_quantile(n - 1) * statistics.stdev(values) / math.sqrt(n)
    return mean, mean - half, mean + half


def fmt(values, scale=1.0, digits=2):
    m, lo, hi = interval([v * scale for v in values])
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def rows(path):
    with open(path) as f:
        return [{k: (float(v) if k != "controller.avoidance.fix" else v) for k, v in r.items()}
                for r in csv.DictReader(f)]


def cells(table, key):
    out = {}
    for r in table:
        out.setdefault(r[key], []).append(r)
    return out


def held(r):
    return r["held_in_avoidance_share"]


def stuck_runs(runs):
    return sum(1 for r in runs if held(r) > 0)


def grid(root):
    table = rows(root / "deadlock-alpha0-beta0" / "results.csv")
    alphas = sorted({r["alpha0"] for r in table})
    betas = sorted({r["beta0"] for r in table})
    print("Share of robot-time held in avoidance (%, mean [95 % CI] over 10 runs of 600 s; "
          "runs with a robot held 5 s or more)\n")
    print("| alpha0 \\ beta0 | " + " | ".join(f"{b:g}" for b in betas) + " |")
    print("|---" * (len(betas) + 1) + "|")
    for a in alphas:
        line = []
        for b in betas:
            runs = [r for r in table if r["alpha0"] == a and r["beta0"] == b]
            line.append(f"{fmt([held(r) for r in runs], 100, 1)}; {stuck_runs(runs)}/{len(runs)}")
        print(f"| {a:g} | " + " | ".join(line) + " |")
    print()


def sensitivity(root, study, key, label):
    table = rows(root / study / "results.csv")
    print(f"| {label} | held in avoidance (% of robot-time) | runs with a robot held | "
          f"stalled (%) | pressed (%) | P |")
    print("|---|---|---|---|---|---|")
    for value, runs in sorted(cells(table, key).items()):
        print(f"| {value:g} | {fmt([held(r) for r in runs], 100, 1)} | "
              f"{stuck_runs(runs)}/{len(runs)} | "
              f"{fmt([r['stalled_share'] for r in runs], 100, 1)} | "
              f"{fmt([r['pressed_share'] for r in runs], 100, 1)} | "
              f"{fmt([r['polarization'] for r in runs])} |")
    print()


FIXES = ["onboard", "pass-forward", "step-forward"]
METRICS = [("held_in_avoidance_share", "held (%)", 100, 1), ("polarization", "P", 1, 2),
           ("mean_distance", "mean distance (m)", 1, 2), ("largest_cluster", "largest cluster", 1, 2),
           ("overlap_percent", "R_o (%)", 1, 2)]


def fixes(root, swept, suffix):
    tables = {f: rows(root / f"deadlock-fix-{f}{suffix}" / "results.csv") for f in FIXES}
    print(f"| {swept} | fix | " + " | ".join(label for _, label, _, _ in METRICS) + " |")
    print("|---|---|" + "---|" * len(METRICS))
    for value in sorted({r[swept] for r in tables["onboard"]}):
        for f in FIXES:
            runs = [r for r in tables[f] if r[swept] == value]
            cols = [fmt([r[k] for r in runs], s, d) for k, _, s, d in METRICS]
            print(f"| {value:g} | {f} | " + " | ".join(cols) + " |")
    print()
    n = len(tables["onboard"])
    print(f"Paired differences from the onboard code over all {n} runs of the {swept} sweep "
          "(the same seeds), mean [95 % CI]:\n")
    print("| fix | " + " | ".join(label for _, label, _, _ in METRICS) + " |")
    print("|---|" + "---|" * len(METRICS))
    key = lambda r: (r[swept], r["repetition"])
    base = {key(r): r for r in tables["onboard"]}
    for f in FIXES[1:]:
        cols = []
        for k, _, s, d in METRICS:
            diffs = [(r[k] - base[key(r)][k]) * s for r in tables[f]]
            cols.append(fmt(diffs, 1, d))
        print(f"| {f} | " + " | ".join(cols) + " |")
    print()


def places(root):
    print("Held faults of the default runs, seeds 0-9 (robot, start, place, nearest wall, "
          "what it touched, back sensors and v at the end):\n")
    print("| seed | robot | start (s) | end | place (m) | to the wall (m) | touching | "
          "back IR at the end | v at the end |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in sorted((root / "default_runs").glob("seed*.json"), key=lambda p: int(p.stem[4:])):
        report = json.load(open(path))
        for f in report["faults"]:
            if f["kind"] != "held-in-avoidance":
                continue
            x, y = f["place_m"]
            wall = min(x, 9 - x, y, 6 - y)
            end = "end" if f["end_s"] is None else f"{f['end_s']:.1f}"
            print(f"| {path.stem[4:]} | {f['robot']} | {f['start_s']:.1f} | {end} | "
                  f"({x:.2f}, {y:.2f}) | {wall:.2f} | {', '.join(f['touching']) or '-'} | "
                  f"{f['prox_at_end'][5]}, {f['prox_at_end'][6]} | {f['v_at_end']:.0f} |")
    print()


def self_test():
    """Coverage of the 95 % interval: 2000 seeded trials of 10 (and of 50) normal and of 10
    skewed (exponential) values with a known mean; the normal cases must cover it in 93-97 % of
    trials, the skewed in at least 88 %."""
    import random
    rng = random.Random(23)
    cases = [("normal, n = 10", 10, lambda: rng.gauss(3.0, 2.0), 3.0, 0.93),
             ("normal, n = 50", 50, lambda: rng.gauss(3.0, 2.0), 3.0, 0.93),
             ("exponential, n = 10", 10, lambda: rng.expovariate(0.5), 2.0, 0.88)]
    ok = True
    for name, n, draw, truth, floor in cases:
        trials = 2000
        covered = 0
        for _ in range(trials):
            _, lo, hi = interval([draw() for _ in range(n)])
            covered += lo <= truth <= hi
        rate = covered / trials
        high = 0.97 if floor > 0.9 else 1.0
        good = floor <= rate <= high
        ok &= good
        print(f"{name}: covered the true mean in {covered} of {trials} trials ({rate:.3f})"
              f"{'' if good else ' OUT OF RANGE'}")
    assert abs(t_quantile(9) - 2.262) < 0.005 and abs(t_quantile(69) - 1.995) < 0.002
    return ok


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(0 if self_test() else 1)
    root = Path(sys.argv[1])
    places(root)
    grid(root)
    sensitivity(root, "deadlock-wall-reflectivity", "arena.inner_wall.ir_reflectivity",
                "inner wall IR reflectivity")
    sensitivity(root, "deadlock-ir-noise", "robot.ir.noise_sigma", "IR noise sigma")
    sensitivity(root, "deadlock-robot-reflectivity", "robot.body.ir_reflectivity",
                "robot body IR reflectivity")
    fixes(root, "beta0", "")
    fixes(root, "alpha0", "-alpha0")
