#!/usr/bin/env python3
"""The balanced method against a vehicle-routing solver (outside CI).

For each instance (a square area of about 85 to 2,500 cells, 4 to 16 UAVs),
plans it with `hexfleet plan --method balanced --json`, then gives the same
cells, sink and fleet to PyVRP (hybrid genetic search, Vidal's HGS-CVRP
family) as a capacitated VRP: one depot (the sink), one client per cell, the
UAVs as vehicles whose capacity is the balanced share of cells
(ceil(cells / UAVs)), straight-line distances in centimetres, `--seconds`
of search. Prints both plans' longest tour and total distance, computed here
from the plan file's coordinates, and both run times.

With `--starts`, PyVRP also keeps the planner's rule that every UAV flies its
start cell: a second load dimension in which each start cell weighs 1 and
each vehicle carries 1, so every vehicle serves exactly one start cell (and
none stays at the depot).

With `--only-needed`, hexfleet flies only the UAVs the longest tour needs
(`hexfleet plan --only-needed`); the UAVs it flies are printed.

With `--capped`, PyVRP gets no cell capacity but our plan's longest tour as
a limit on every route's length: the smallest total it finds within our
longest tour says how far our total is from what that longest allows.

    pip install pyvrp numpy
    python3 benches/vrp_compare.py [--hexfleet PATH] [--seconds 10] [--tours best]
"""

import argparse
import json
import math
import subprocess
import sys
import time

try:
    import numpy as np
    import pyvrp
    from pyvrp.stop import MaxRuntime
except ImportError:  # pragma: no cover - a tool outside CI
    sys.exit("needs pyvrp and numpy: pip install pyvrp numpy")

# (area, UAVs): 85, 161, about 500, 1,000 and 2,500 cells.
INSTANCES = [
    ("300x300", 4), ("300x300", 8), ("300x300", 16),
    ("400x400", 4), ("400x400", 8),
    ("735x735", 4), ("735x735", 8), ("735x735", 16),
    ("1040x1040", 4), ("1040x1040", 8), ("1040x1040", 16),
    ("1640x1640", 4), ("1640x1640", 8), ("1640x1640", 16),
]


def ours(binary, area, uavs, tours, only_needed=False):
    cmd = [binary, "plan", "--area", area, "--uavs", str(uavs), "--method", "balanced", "--json"]
    if tours:
        cmd += ["--tours", tours]
    if only_needed:
        cmd += ["--only-needed"]
    started = time.time()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out), time.time() - started


def tour_length(coords, tour):
    return sum(math.dist(coords[tour[k]], coords[tour[(k + 1) % len(tour)]]) for k in range(len(tour)))


def solve_vrp(coords, sink, cells, uavs, seconds, seed, starts=None, cap_m=None):
    points = [coords[sink]] + [coords[c] for c in cells]
    xy = np.array(points)
    dist = np.rint(np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(-1)) * 100).astype(np.int64)
    capacity = len(cells) if cap_m else math.ceil(len(cells) / uavs)
    limit = {"max_distance": int(cap_m * 100)} if cap_m else {}
    data = pyvrp.ProblemData(
        locations=[pyvrp.Location(x=float(x), y=float(y)) for x, y in points],
        clients=[
            pyvrp.Client(location=i + 1, delivery=[1, int(c in starts)] if starts else [1])
            for i, c in enumerate(cells)
        ],
        depots=[pyvrp.Depot(location=0)],
        vehicle_types=[pyvrp.VehicleType(num_available=uavs, capacity=[capacity, 1] if starts else [capacity], **limit)],
        distance_matrices=[dist],
        duration_matrices=[np.zeros_like(dist)],
    )
    started = time.time()
    result = pyvrp.solve(data, stop=MaxRuntime(seconds), seed=seed, display=False)
    took = time.time() - started
    routes = []
    for route in result.best.routes():
        visits = [a.idx for a in route if a.is_client()]
        # A visit's idx is its client's index (client k: location k + 1).
        routes.append(([sink] + [cells[v] for v in visits], route.distance() / 100))
    return routes, result.best.is_feasible(), took


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hexfleet", default="target/release/hexfleet")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--tours", default=None, help="passed to hexfleet plan --tours")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--starts", action="store_true", help="every vehicle serves one start cell (all UAVs fly)")
    ap.add_argument("--capped", action="store_true", help="no cell capacity; our longest tour limits every route")
    ap.add_argument("--only", default=None, help="only this area, e.g. 300x300")
    ap.add_argument("--only-needed", action="store_true", help="hexfleet plan --only-needed: only the UAVs needed fly")
    args = ap.parse_args()
    print("| area | cells | UAVs | longest: ours | PyVRP | diff | total: ours | PyVRP | diff | time: ours | PyVRP |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    worst = {"longest": -1e9, "total": -1e9}
    for area, uavs in INSTANCES:
        if args.only and area != args.only:
            continue
        plan, our_time = ours(args.hexfleet, area, uavs, args.tours, args.only_needed)
        coords = {c["id"]: (c["x_m"], c["y_m"]) for c in plan["cells"]}
        sink = plan["sink"]
        cells = sorted(c for c in coords if c != sink)
        our_lengths = [tour_length(coords, t) for t in plan["tours"]]
        starts = set(plan["starts"]) if args.starts else None
        cap_m = max(our_lengths) + 0.01 if args.capped else None
        routes, feasible, vrp_time = solve_vrp(coords, sink, cells, uavs, args.seconds, args.seed, starts, cap_m)
        vrp_lengths = [tour_length(coords, r) for r, _ in routes]
        # PyVRP's own (rounded) lengths say the visits were read right.
        assert all(abs(tour_length(coords, r) - d) < 0.01 * len(r) + 0.01 for r, d in routes), "routes misread"
        visited = sorted(c for r, _ in routes for c in r[1:])
        assert visited == cells, "PyVRP's routes do not visit every cell once"
        ol, vl = max(our_lengths), max(vrp_lengths)
        ot, vt = sum(our_lengths), sum(vrp_lengths)
        # Positive: ours is longer than PyVRP's.
        dl, dt = 100 * (ol / vl - 1), 100 * (ot / vt - 1)
        worst["longest"] = max(worst["longest"], dl)
        worst["total"] = max(worst["total"], dt)
        flag = "" if feasible else " (PyVRP infeasible)"
        if len(plan["tours"]) < uavs:
            flag += f"; ours: {len(plan['tours'])} fly"
        print(f"| {area} | {len(cells)} | {uavs} | {ol:.1f} | {vl:.1f} | {dl:+.2f} % | {ot:.1f} | {vt:.1f} | {dt:+.2f} % | {our_time:.2f} s | {vrp_time:.1f} s, {len(routes)} routes{flag} |")
        sys.stdout.flush()
    print()
    print(f"worst: longest {worst['longest']:+.2f} %, total {worst['total']:+.2f} % (positive: ours longer)")


if __name__ == "__main__":
    main()
