#!/usr/bin/env python3
"""Plan quality on the single-depot min-max mTSP benchmarks (outside CI).

Runs `hexfleet plan --points` (balanced, one base, no endurance, speed 1,
no hover) on every instance of `--data` (default `benches/data/mtsplib`:
TSPLIB's eil51, berlin52, eil76, rat99 and kroA100 coordinates as
`x_m,y_m`, the first row the depot, the rest the points; and
`best_known.json`, the published best-known longest tours per instance,
m and distance convention, each with its source and its strength:
optimal, strong, weak or unverified). Each plan's longest tour is recomputed here from the plan
file's coordinates with unrounded Euclidean distances (none is read from
hexfleet's own metrics) and set against the published best-known value of
`best_known.json` for that instance, m and distance convention.

    python3 benches/mtsp_minmax.py [--hexfleet PATH] [--data DIR] [--markdown]
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def longest_tour(plan):
    """The longest closed tour of a plan file, from its own coordinates."""
    points = [(p["x_m"], p["y_m"]) for p in plan["scenario"]["points"]]
    bases = [(b["x_m"], b["y_m"]) for b in plan["bases"]]

    def at(i):
        return points[i] if i < len(points) else bases[0]

    seen = set()
    worst = 0.0
    for tour in plan["tours"]:
        length = sum(math.dist(at(tour[k]), at(tour[(k + 1) % len(tour)])) for k in range(len(tour)))
        seen.update(tour[1:])
        worst = max(worst, length)
    assert seen == set(range(len(points))), "every point once"
    return worst, plan["metrics"]["longest_lower_bound_m"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hexfleet", default=os.path.join(
        os.environ.get("CARGO_TARGET_DIR", os.path.expanduser("~/.cache/hexfleet-target")), "release", "hexfleet"))
    ap.add_argument("--data", default=os.path.join(HERE, "data", "mtsplib"))
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = ap.parse_args()
    with open(os.path.join(args.data, "best_known.json")) as f:
        known = [k for k in json.load(f) if k["distance"] == "unrounded euclidean"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for entry in known:
            name, m = entry["instance"], entry["m"]
            with open(os.path.join(args.data, name + ".csv")) as f:
                table = list(csv.reader(f))[1:]
            depot, points = table[0], table[1:]
            pts = os.path.join(tmp, f"{name}.csv")
            with open(pts, "w") as f:
                f.write("x_m,y_m\n" + "".join(f"{x},{y}\n" for x, y in points))
            out = os.path.join(tmp, "plan.json")
            cmd = [args.hexfleet, "plan", "--points", pts, "--base", f"xy:{depot[0]},{depot[1]}",
                   "--uavs", str(m), "--method", "balanced", "--speed", "1", "--hover", "0", "--out", out]
            started = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            seconds = time.perf_counter() - started
            with open(out) as f:
                longest, bound = longest_tour(json.load(f))
            gap = 100.0 * (longest / entry["best_known"] - 1.0)
            rows.append((name, m, longest, entry["best_known"], entry["strength"], gap, bound, seconds))
            if not args.markdown:
                print(f"{name:9} m={m:<3} longest {longest:10.4f}  best known {entry['best_known']:10.4f} "
                      f"({entry['strength']:10})  gap {gap:+6.2f} %  bound {bound:9.2f}  {seconds:5.2f} s", flush=True)
    gaps = [r[5] for r in rows]
    if args.markdown:
        print("| instance | m | longest tour | best known (strength) | gap | spanning bound | time |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for name, m, longest, best, strength, gap, bound, seconds in rows:
            print(f"| {name} | {m} | {longest:.2f} | {best:.2f} ({strength}) | {gap:+.2f} % | {bound:.1f} | {seconds:.2f} s |")
    print(f"\n{len(rows)} instances: mean gap {sum(gaps) / len(gaps):+.2f} %, worst {max(gaps):+.2f} %, "
          f"longest time {max(r[7] for r in rows):.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
