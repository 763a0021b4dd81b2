#!/usr/bin/env python3
"""Explains every altitude of an exported QGroundControl mission over terrain.

    python3 benches/terrain_check.py MISSION.plan DEM.tif [--agl 30] [--tolerance 3]

Reads the `.plan` (frame 0, altitudes above mean sea level, as `hexfleet export
--format qgc` writes a plan flown over an elevation model) and the GeoTIFF
elevation model with its own reader (standard library only: one band of
uncompressed 16-bit integers or 32-bit floats, EPSG:4326, a tie point and a
pixel scale), independent of hexfleet's. For every mission item it prints what
the altitude is: the take-off to the base's ground + AGL, each cell's waypoint
at its ground + AGL, each climb point over the ridge it clears. Then it samples
every leg every metre and checks that it keeps AGL - tolerance above the
ground. Exit status 1 if a cell is not at its AGL within 0.1 m or a leg comes
closer than the rule (outside the first and last sample spacing of a leg,
where the clearance is its waypoint's own).
"""

import argparse
import json
import math
import struct
import sys


def read_geotiff(path):
    """The model: (west, north, dx, dy, cols, rows, values, nodata)."""
    data = open(path, "rb").read()
    order = {b"II": "<", b"MM": ">"}[data[:2]]
    (ifd,) = struct.unpack(order + "I", data[4:8])
    (count,) = struct.unpack(order + "H", data[ifd:ifd + 2])
    sizes = {1: 1, 2: 1, 3: 2, 4: 4, 11: 4, 12: 8, 16: 8}
    codes = {1: "B", 2: "s", 3: "H", 4: "I", 11: "f", 12: "d", 16: "Q"}
    tags = {}
    for k in range(count):
        at = ifd + 2 + 12 * k
        tag, kind, n = struct.unpack(order + "HHI", data[at:at + 8])
        size = sizes[kind] * n
        where = at + 8 if size <= 4 else struct.unpack(order + "I", data[at + 8:at + 12])[0]
        raw = data[where:where + size]
        if kind == 2:
            tags[tag] = raw.rstrip(b"\0").decode()
        else:
            tags[tag] = list(struct.unpack(order + codes[kind] * n, raw))
    cols, rows = tags[256][0], tags[257][0]
    bits, fmt = tags[258][0], tags.get(339, [1])[0]
    if tags.get(259, [1])[0] != 1:
        sys.exit("this reader takes uncompressed GeoTIFFs only")
    code = {(16, 2): "h", (16, 1): "H", (32, 3): "f"}[(bits, fmt)]
    raw = b"".join(data[o:o + c] for o, c in zip(tags[273], tags[279]))
    values = struct.unpack(order + code * (cols * rows), raw[: cols * rows * (bits // 8)])
    dx, dy = tags[33550][0], tags[33550][1]
    west, north = tags[33922][3], tags[33922][4]
    nodata = float(tags[42113]) if 42113 in tags else None
    return west, north, dx, dy, cols, rows, values, nodata


def height(model, lat, lon):
    """Bilinear between the samples (pixel middles), clamped at the edges."""
    west, north, dx, dy, cols, rows, values, nodata = model
    u = min(max((lon - west) / dx - 0.5, 0.0), cols - 1.0)
    v = min(max((north - lat) / dy - 0.5, 0.0), rows - 1.0)
    i, j = min(int(u), cols - 2), min(int(v), rows - 2)
    fu, fv = u - i, v - j
    corners = [values[(j + b) * cols + i + a] for b in (0, 1) for a in (0, 1)]
    if nodata is not None and nodata in corners:
        raise ValueError(f"nodata at {lat}, {lon}")
    top = corners[0] * (1 - fu) + corners[1] * fu
    bottom = corners[2] * (1 - fu) + corners[3] * fu
    return top * (1 - fv) + bottom * fv


def metres(a, b):
    """Distance between two (lat, lon) points, metres (a local plane)."""
    lat = math.radians((a[0] + b[0]) / 2)
    return math.hypot((b[0] - a[0]) * 111132.0, (b[1] - a[1]) * 111320.0 * math.cos(lat))


def main():
    args = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    args.add_argument("mission")
    args.add_argument("dem")
    args.add_argument("--agl", type=float, default=None, help="default: the cells' median height above the ground")
    args.add_argument("--tolerance", type=float, default=None, help="default: 10 %% of the AGL")
    a = args.parse_args()
    model = read_geotiff(a.dem)
    mission = json.load(open(a.mission))["mission"]
    home = mission["plannedHomePosition"]
    items = mission["items"]
    if any(i["frame"] != 0 for i in items if i["command"] != 20):
        sys.exit("the mission's altitudes are not above mean sea level (frame 0)")
    points = []
    for i in items:
        p = i["params"]
        if i["command"] in (16, 22):
            points.append({"cmd": i["command"], "hold": p[0], "lat": p[4], "lon": p[5], "alt": p[6]})
    ground_home = height(model, home[0], home[1])
    cells = [p for p in points if p["cmd"] == 16 and p["hold"] > 0]
    agls = sorted(p["alt"] - height(model, p["lat"], p["lon"]) for p in cells)
    agl = a.agl if a.agl is not None else agls[len(agls) // 2]
    tol = a.tolerance if a.tolerance is not None else 0.1 * agl
    print(f"home {home[0]:.7f}, {home[1]:.7f}: the file says {home[2]:.2f} m, the model {ground_home:.2f} m")
    print(f"AGL {agl:.1f} m, legs keep at least {agl - tol:.1f} m above the ground")
    bad = 0
    for k, p in enumerate(points):
        ground = height(model, p["lat"], p["lon"])
        above = p["alt"] - ground
        if p["cmd"] == 22:
            what = f"take-off to {p['alt']:.2f} m = base ground {ground:.2f} + AGL {above:.2f}"
        elif p["hold"] > 0:
            ok = abs(above - agl) <= 0.1
            bad += not ok
            what = f"cell waypoint {p['alt']:.2f} m = ground {ground:.2f} + {above:.2f}" + ("" if ok else "  <-- not the AGL")
        else:
            what = f"climb or bend point {p['alt']:.2f} m = ground {ground:.2f} + {above:.2f} (clears the ground between waypoints)"
        print(f"{k + 1:4d} {what}")
    spacing = max(model[2] * 111320.0 * math.cos(math.radians(model[1])), model[3] * 111132.0)
    lowest = (math.inf, None)
    path = points + [{"lat": home[0], "lon": home[1], "alt": points[0]["alt"]}]
    for k in range(len(path) - 1):
        p, q = path[k], path[k + 1]
        length = metres((p["lat"], p["lon"]), (q["lat"], q["lon"]))
        n = max(1, math.ceil(length))
        for s in range(n + 1):
            t = s / n
            if min(t, 1 - t) * length < spacing:
                continue
            lat, lon = p["lat"] + (q["lat"] - p["lat"]) * t, p["lon"] + (q["lon"] - p["lon"]) * t
            clearance = p["alt"] + (q["alt"] - p["alt"]) * t - height(model, lat, lon)
            if clearance < lowest[0]:
                lowest = (clearance, k + 1)
    rule = lowest[0] >= agl - tol - 0.05
    bad += not rule
    print(f"lowest clearance {lowest[0]:.2f} m, on the leg after item {lowest[1]} ({'keeps' if rule else 'BREAKS'} the rule)")
    print(f"{len(points)} items, {len(cells)} cells: {'all explained' if bad == 0 else f'{bad} problems'}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
