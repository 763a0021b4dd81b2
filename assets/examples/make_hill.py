#!/usr/bin/env python3
"""Writes hill.tif: a synthetic elevation model under the example field.

A GeoTIFF (little-endian, one uncompressed strip of 32-bit floats, EPSG:4326,
PixelIsArea, nodata -9999) written by hand with the standard library only:
a valley floor at 120 m rising gently to the east, a round hill of 60 m
north-east of the field's centre, and a narrow ridge 22 m high running
north-south across the field. Run it from this folder; the file is
deterministic.
"""

import math
import struct

WEST, NORTH = 1.7400, 48.3230
STEP = 0.0001  # degrees: about 7.4 m east-west, 11.1 m north-south here
COLS, ROWS = 280, 180
NODATA = -9999.0


def height(lon, lat):
    """Metres above the geoid at (lon, lat)."""
    x = (lon - 1.7530) * 111320.0 * math.cos(math.radians(48.314))
    y = (lat - 48.3140) * 110540.0
    floor = 120.0 + 0.01 * x
    hill = 60.0 * math.exp(-((x - 250.0) ** 2 + (y - 120.0) ** 2) / (2 * 220.0 ** 2))
    ridge = 22.0 * math.exp(-((x + 150.0 + 0.2 * y) ** 2) / (2 * 14.0 ** 2))
    return floor + hill + ridge


def tags(entries):
    """The IFD entries as (tag, type, count, payload bytes), sorted."""
    return sorted(entries, key=lambda e: e[0])


def main():
    data = bytearray()
    for row in range(ROWS):
        lat = NORTH - (row + 0.5) * STEP
        for col in range(COLS):
            lon = WEST + (col + 0.5) * STEP
            data += struct.pack("<f", round(height(lon, lat), 2))
    keys = [1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 1, 2048, 0, 1, 4326]
    SHORT, LONG, DOUBLE, ASCII = 3, 4, 12, 2
    nodata = b"-9999\0"
    entries = tags([
        (256, SHORT, 1, struct.pack("<H", COLS)),
        (257, SHORT, 1, struct.pack("<H", ROWS)),
        (258, SHORT, 1, struct.pack("<H", 32)),
        (259, SHORT, 1, struct.pack("<H", 1)),
        (262, SHORT, 1, struct.pack("<H", 1)),
        (273, LONG, 1, None),  # strip offset, filled below
        (277, SHORT, 1, struct.pack("<H", 1)),
        (278, SHORT, 1, struct.pack("<H", ROWS)),
        (279, LONG, 1, struct.pack("<I", len(data))),
        (284, SHORT, 1, struct.pack("<H", 1)),
        (339, SHORT, 1, struct.pack("<H", 3)),
        (33550, DOUBLE, 3, struct.pack("<3d", STEP, STEP, 0.0)),
        (33922, DOUBLE, 6, struct.pack("<6d", 0, 0, 0, WEST, NORTH, 0)),
        (34735, SHORT, len(keys), struct.pack(f"<{len(keys)}H", *keys)),
        (42113, ASCII, len(nodata), nodata),
    ])
    ifd_size = 2 + 12 * len(entries) + 4
    extra_at = 8 + ifd_size
    extra = bytearray()
    payloads = {}
    for tag, _, _, payload in entries:
        if payload is not None and len(payload) > 4:
            payloads[tag] = extra_at + len(extra)
            extra += payload
            if len(extra) % 2:
                extra += b"\0"
    strip_at = extra_at + len(extra)
    out = bytearray(b"II*\0" + struct.pack("<I", 8))
    out += struct.pack("<H", len(entries))
    for tag, kind, count, payload in entries:
        if tag == 273:
            payload = struct.pack("<I", strip_at)
        if tag in payloads:
            field = struct.pack("<I", payloads[tag])
        else:
            field = payload.ljust(4, b"\0")
        out += struct.pack("<HHI", tag, kind, count) + field
    out += struct.pack("<I", 0)
    out += extra + data
    with open("hill.tif", "wb") as f:
        f.write(out)


if __name__ == "__main__":
    main()
