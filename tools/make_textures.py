#!/usr/bin/env python3
"""Generate illum's own small test textures (issue 4: textures in scenes/ are made by us).

Usage: tools/make_textures.py OUTPUT_DIR

Pure Python (zlib + struct PNG writer, no PIL); the output is deterministic byte for byte.
Image rows are written top row first (PNG order). "Lower" in the texture means v < 0.5, i.e. the
BOTTOM rows of the image, because OBJ's v runs upward.
"""

import math
import os
import struct
import sys
import zlib


def write_png(path, width, height, channels, pixel):
    """pixel(x, y_from_top) -> tuple of `channels` ints in 0..255."""
    color_type = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    raw = bytearray()
    for y in range(height):
        raw.append(0)  # filter: none
        for x in range(width):
            raw.extend(pixel(x, y))
    def chunk(tag, data):
        c = tag + data
        return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, color_type, 0, 0, 0)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(bytes(raw), 9))
    png += chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def quadrants(n=64):
    # lower-left red, lower-right green, upper-left blue, upper-right white (lower = bottom rows)
    def px(x, y):
        lower = y >= n // 2
        right = x >= n // 2
        if lower:
            return (0, 255, 0) if right else (255, 0, 0)
        return (255, 255, 255) if right else (0, 0, 255)
    return px


def arrow_mask(x, y, n):
    """1 inside an upward arrow drawn in an n x n face (y from top), else 0."""
    cx = n / 2
    if y < n * 0.45:  # head: a triangle pointing up
        half = (y - n * 0.15) * 0.6
        return 1 if y >= n * 0.15 and abs(x + 0.5 - cx) <= half else 0
    return 1 if y < n * 0.85 and abs(x + 0.5 - cx) <= n * 0.08 else 0


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    p = lambda name: os.path.join(out, name)

    write_png(p("quadrants.png"), 64, 64, 3, quadrants(64))
    write_png(p("grey128.png"), 16, 16, 1, lambda x, y: (128,))
    # Decal: a colour (orange) with a half-transparent alpha (128) everywhere.
    write_png(p("decal_rgba.png"), 16, 16, 4, lambda x, y: (255, 128, 0, 128))
    # Channels with distinct values, for -imfchan r/g/b/m/l.
    write_png(p("channels_rgba.png"), 8, 8, 4, lambda x, y: (200, 100, 50, 150))

    # Height map: smooth bumps, h = 0.5 + 0.5 sin(2πu·4) sin(2πv·4).
    def height(x, y, n=128):
        u = (x + 0.5) / n
        v = 1 - (y + 0.5) / n
        h = 0.5 + 0.5 * math.sin(2 * math.pi * 4 * u) * math.sin(2 * math.pi * 4 * v)
        return (int(round(255 * h)),)
    write_png(p("height_bumps.png"), 128, 128, 1, height)

    # Tangent-space normal map (+Y green, OpenGL) of the same bumps: n = normalize(-dh/du, -dh/dv, k).
    def normal(x, y, n=128):
        u = (x + 0.5) / n
        v = 1 - (y + 0.5) / n
        w = 2 * math.pi * 4
        dhdu = 0.5 * w * math.cos(w * u) * math.sin(w * v) * 0.05
        dhdv = 0.5 * w * math.sin(w * u) * math.cos(w * v) * 0.05
        nx, ny, nz = -dhdu, -dhdv, 1.0
        l = math.sqrt(nx * nx + ny * ny + nz * nz)
        return tuple(int(round(255 * (0.5 * c / l + 0.5))) for c in (nx, ny, nz))
    write_png(p("normal_bumps.png"), 128, 128, 3, normal)
    write_png(p("normal_flat.png"), 8, 8, 3, lambda x, y: (128, 128, 255))

    # Lat-long environment (+Y up, v = 0 at the top row = +Y): sky gradient over a ground colour,
    # with a marker at u = 0.5 (the -Z direction, image centre).
    def env(x, y, w=64, h=32):
        u = (x + 0.5) / w
        v = (y + 0.5) / h
        if abs(u - 0.5) < 0.03 and abs(v - 0.5) < 0.06:
            return (255, 0, 0)
        if v < 0.5:
            t = v / 0.5
            return (int(60 + 120 * t), int(120 + 100 * t), 255)
        return (90, 70, 40)
    write_png(p("env_latlong.png"), 64, 32, 3, env)

    # Cube faces: one colour each, a white upward arrow (image "up") and a horizontal gradient
    # (dark on the left, bright on the right) so flips and rotations show.
    faces = {
        "top": (220, 220, 60), "bottom": (120, 60, 20), "front": (200, 40, 40),
        "back": (40, 160, 60), "left": (40, 80, 200), "right": (160, 60, 180),
    }
    n = 32
    for name, (r, g, b) in faces.items():
        def face(x, y, r=r, g=g, b=b):
            if arrow_mask(x, y, n):
                return (255, 255, 255)
            k = 0.35 + 0.65 * (x + 0.5) / n
            return (int(r * k), int(g * k), int(b * k))
        write_png(p("cube_%s.png" % name), n, n, 3, face)

    # Checker: 8 x 8 squares over 64 x 64, black/white, the lower-left square black.
    write_png(p("checker.png"), 64, 64, 1,
              lambda x, y: (255 if ((x // 8) + ((63 - y) // 8)) % 2 else 0,))
    return 0


if __name__ == "__main__":
    sys.exit(main())
