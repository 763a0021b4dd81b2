#!/usr/bin/env python3
"""Tour quality against LKH-3, an independent solver (outside CI).

Plans each scenario with `hexfleet plan --json`, then solves every UAV's
tour (the sink and its cells) again with LKH-3 through the `elkai` package,
and prints the gap of our tour to LKH-3's, mean and worst, per tour size.
Above `--lkh-max` points LKH-3 is not run; the gap is then taken to a lower
bound of the tour instead (every leg between two cells is at least the
lattice spacing, and the two legs at the sink at least its two nearest
cells' distances), which overstates the gap to any solver.

    pip install elkai
    python3 benches/tour_gap.py [--hexfleet PATH] [--tours best|paper] [--quick]

Every figure is computed here from the plan file's cell coordinates; none is
read from hexfleet's own metrics.
"""

import argparse
import hashlib
import json
import os
import math
import subprocess
import sys
import time

try:
    from elkai import _elkai
except ImportError:  # pragma: no cover - a tool outside CI
    sys.exit("needs the elkai package (LKH-3): pip install elkai")

# (area, UAVs, methods): tours of about 5 to 100,000 points.
SCENARIOS = [
    ("100x100", 4, ["cluster", "coalition", "coalition-all", "balanced"]),
    ("200x200", 4, ["cluster", "coalition", "coalition-all", "balanced"]),
    ("300x300", 4, ["cluster", "coalition", "coalition-all", "balanced"]),
    ("300x300", 2, ["cluster", "coalition", "coalition-all", "balanced"]),
    ("1000x700", 4, ["cluster", "coalition", "coalition-all", "balanced"]),
    ("1000x700", 16, ["balanced"]),
    ("1000x1000", 1, ["balanced"]),
    ("3000x3000", 4, ["cluster", "balanced"]),
    ("3000x3000", 16, ["balanced"]),
    ("3200x3200", 1, ["balanced"]),
    ("10194x10194", 16, ["cluster", "balanced"]),
    ("10194x10194", 1, ["balanced"]),
]
QUICK = SCENARIOS[:6]

BUCKETS = [(0, 100), (100, 1000), (1000, 10_000), (10_000, 200_000)]


def plan(binary, area, uavs, method, tours):
    cmd = [binary, "plan", "--area", area, "--uavs", str(uavs), "--method", method, "--json"]
    if tours:
        cmd += ["--tours", tours]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def length(points, order):
    return sum(math.dist(points[order[k]], points[order[(k + 1) % len(order)]]) for k in range(len(order)))


def lkh(points, seed=1):
    """LKH-3's tour of `points` (coordinates in millimetres, EUC_2D)."""
    n = len(points)
    params = ["RUNS = 1", "PROBLEM_FILE = :stdin:", "TRACE_LEVEL = 0", f"SEED = {seed}"]
    if n > 1500:
        # Sparse candidates and a short ascent: LKH's defaults are quadratic.
        params += ["CANDIDATE_SET_TYPE = POPMUSIC", "INITIAL_PERIOD = 100", f"MAX_TRIALS = {min(n, 1000)}"]
    problem = [f"TYPE : TSP", f"DIMENSION : {n}", "EDGE_WEIGHT_TYPE : EUC_2D", "NODE_COORD_SECTION"]
    problem += [f"{i + 1} {x * 1000:.0f} {y * 1000:.0f}" for i, (x, y) in enumerate(points)]
    order = _elkai.solve_problem("\n".join(params) + "\n", "\n".join(problem) + "\n")
    return [i - 1 for i in order]


CACHE = os.path.expanduser("~/.cache/hexfleet-lkh.json")


def cached_lkh(points):
    """LKH-3's tour length of `points`, remembered by the points (a plan's
    regions do not change with its tour setting, so reruns reuse them)."""
    key = hashlib.sha256(json.dumps([(round(x, 3), round(y, 3)) for x, y in points]).encode()).hexdigest()
    try:
        with open(CACHE) as f:
            cache = json.load(f)
    except (OSError, ValueError):
        cache = {}
    if key in cache:
        return cache[key], 0.0
    started = time.time()
    value = length(points, lkh(points))
    took = time.time() - started
    cache[key] = value
    os.makedirs(os.path.dirname(CACHE), exist_ok=True)
    with open(CACHE + ".tmp", "w") as f:
        json.dump(cache, f)
    os.replace(CACHE + ".tmp", CACHE)
    return value, took


def lower_bound(points, spacing):
    """Every cell-to-cell leg is at least `spacing`; point 0 is the sink."""
    sink = points[0]
    near = sorted(math.dist(sink, p) for p in points[1:])
    return near[0] + near[1] + (len(points) - 2) * spacing


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hexfleet", default="target/release/hexfleet")
    ap.add_argument("--tours", default=None, help="passed to hexfleet plan --tours")
    ap.add_argument("--quick", action="store_true", help="only the scenarios up to 1000 x 700 m")
    ap.add_argument("--only", default=None, help="only the scenarios of this area, e.g. 10194x10194")
    ap.add_argument("--lkh-max", type=int, default=12_000, help="largest tour given to LKH-3")
    ap.add_argument("--sample", type=int, default=4, help="tours of over 3,000 points given to LKH-3 per plan")
    args = ap.parse_args()

    rows = {}  # (method, bucket) -> list of (gap, reference)
    print("| scenario | method | UAV | points | ours (m) | LKH-3 (m) | gap | LKH-3 time |")
    print("|---|---|---|---|---|---|---|---|")
    for area, uavs, methods in QUICK if args.quick else SCENARIOS:
        if args.only and area != args.only:
            continue
        for method in methods:
            p = plan(args.hexfleet, area, uavs, method, args.tours)
            coords = {c["id"]: (c["x_m"], c["y_m"]) for c in p["cells"]}
            spacing = math.sqrt(3) * p["scenario"]["radius_m"]
            large = 0
            for uav, tour in enumerate(p["tours"]):
                points = [coords[c] for c in tour]
                n = len(points)
                if n < 4:
                    continue  # a tour of 3 points has one order
                if 3000 < n <= args.lkh_max:
                    large += 1
                    if large > args.sample:
                        continue  # LKH-3 takes minutes at this size: the first few tours only
                ours = length(points, list(range(n)))
                if n <= args.lkh_max:
                    ref, seconds = cached_lkh(points)
                    took, kind = (f"{seconds:.1f} s" if seconds else "cached"), "LKH-3"
                else:
                    ref, took, kind = lower_bound(points, spacing), "-", "bound"
                gap = ours / ref - 1.0
                bucket = next(b for b in BUCKETS if b[0] <= n < b[1])
                rows.setdefault((method, bucket), []).append((gap, kind))
                print(f"| {area} x{uavs} | {method} | {uav} | {n} | {ours:.1f} | {ref:.1f} {kind if kind != 'LKH-3' else ''} | {100 * gap:+.3f} % | {took} |")
                sys.stdout.flush()
    print()
    print("| method | tour points | tours | mean gap | worst gap | against |")
    print("|---|---|---|---|---|---|")
    for (method, (lo, hi)), gaps in sorted(rows.items()):
        g = [x for x, _ in gaps]
        kinds = sorted({k for _, k in gaps})
        print(f"| {method} | {lo}-{hi - 1} | {len(g)} | {100 * sum(g) / len(g):+.3f} % | {100 * max(g):+.3f} % | {', '.join(kinds)} |")


if __name__ == "__main__":
    main()
