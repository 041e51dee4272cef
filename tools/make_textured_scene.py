#!/usr/bin/env python3
"""Writes a textured benchmark scene for texture filtering (not committed; the bench makes it).

Usage: tools/make_textured_scene.py OUTPUT_DIR [--scale N] [--size PIXELS]

OUTPUT_DIR gets textured.obj, textured.mtl, textured.toml and textures/*.png:
  - a brick ground plane, map_Kd and bump -bm tiled (-s), seen at a grazing angle so that
    lookups far away minify (mip-mapping);
  - a grid of spheres, boxes and upright panels in six textured materials: checker, decal
    emblem, metal with map_Ks and map_Ns, stone with a tangent-space normal map, polka dots,
    marble;
  - foliage: many quads with a leaf-sprig map_d cut-out (and map_Kd) standing at different
    depths, plus a tilted canopy above the grid, so camera and shadow rays pass through
    cut-outs;
  - a directional sun and a sky colour; [render] 512x512, 16 spp.
--scale N multiplies the number of objects and foliage quads (the grid grows in depth).
--size sets the texture resolution (default 1024: about 8 s on the 2-core bench machine, half
of it in make_textures.write_png and zlib; --size 512: about 2.3 s).

Every image is a different procedural picture (so the .tx cache cannot merge any two), made
in pure Python (no numpy) from tileable value noise, row lists and lookup tables, and written
with the PNG writer of make_textures.py. Output is deterministic byte for byte.
"""
import argparse
import math
import os
import random
import sys
import time

from make_texture_scenes import Obj, write
from make_textures import write_png

# --------------------------------------------------------------------------------------------
# Image building blocks. An image is a list of rows (top row first, PNG order); a row is a list
# of numbers or, ready to write, a bytes object of width * channels bytes.


def save(path, n, channels, rows):
    write_png(path, n, n, channels, lambda x, y: rows[y][channels * x:channels * x + channels])


def value_noise(n, cells_x, cells_y, seed):
    """Smooth value noise in [0, 1), tileable with period n; cells_x x cells_y lattice cells."""
    r = random.Random(seed)
    lattice = [[r.random() for _ in range(cells_x)] for _ in range(cells_y)]

    def weights(cells):
        i0, i1, w = [], [], []
        for p in range(n):
            f = p * cells / n
            i = int(f)
            t = f - i
            i0.append(i % cells)
            i1.append((i + 1) % cells)
            w.append(t * t * (3 - 2 * t))
        return i0, i1, w

    xi0, xi1, xw = weights(cells_x)
    across = [[a[p] + (a[q] - a[p]) * t for p, q, t in zip(xi0, xi1, xw)] for a in lattice]
    yi0, yi1, yw = weights(cells_y)
    return [[a + (b - a) * t for a, b in zip(across[i], across[j])]
            for i, j, t in zip(yi0, yi1, yw)]


_fbm_cache = {}


def fbm(n):
    """Fractal value noise in [0, 1), tileable, 4 to 128 lattice cells across (6 octaves).
    Computed once per size; each texture uses its own rolled copy (noise())."""
    if n not in _fbm_cache:
        layers = [value_noise(n, 4 << k, 4 << k, 100 + k) for k in range(6) if 4 << k <= n]
        while len(layers) < 6:
            layers.append(layers[-1])
        norm = 1 / (1 + 1 / 2 + 1 / 4 + 1 / 8 + 1 / 16 + 1 / 32)
        _fbm_cache[n] = [[(a + 0.5 * b + 0.25 * c + 0.125 * d + 0.0625 * e + 0.03125 * f) * norm
                          for a, b, c, d, e, f in zip(*rows)] for rows in zip(*layers)]
    return _fbm_cache[n]


def noise(n, dx, dy, freq=1):
    """The shared fbm at `freq` times its frequency (1, 2, 4, ...), rolled by (dx, dy) pixels:
    a different-looking tileable field for each texture, at the cost of a copy."""
    rows = fbm(n)
    if freq > 1:
        rows = [row[::freq] * freq for row in rows[::freq]] * freq
    return [rows[(y + dy) % n][dx % n:] + rows[(y + dy) % n][:dx % n] for y in range(n)]


def grain(n, seed):
    """White noise rows, ints 0..255."""
    r = random.Random(seed)
    return [list(r.randbytes(n)) for _ in range(n)]


def ramp(stops, steps=256):
    """A palette: `steps` 3-byte colours interpolated through (position 0..1, (r, g, b)) stops."""
    out = []
    for i in range(steps):
        t = i / (steps - 1) if steps > 1 else 0.0
        for (t0, c0), (t1, c1) in zip(stops, stops[1:]):
            if t <= t1:
                k = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
                out.append(bytes(max(0, min(255, int(round(a + (b - a) * k))))
                                 for a, b in zip(c0, c1)))
                break
    return out


def colour_rows(index_rows, palette):
    return [b"".join([palette[i] for i in row]) for row in index_rows]


# --------------------------------------------------------------------------------------------
# The textures. Each returns nothing and writes its PNG(s) into `d`.


def bricks(d, n):
    """Ground: running-bond bricks, 16 x 32 per image, per-brick colour, mortar grooves."""
    cols, brick_rows = 16, 32
    bw, bh = n // cols, n // brick_rows
    m = max(1, round(3 * n / 1024))      # mortar width
    bevel = max(1, round(6 * n / 1024))  # rounded brick edge, for the bump
    r = random.Random(11)
    variant = [[r.randrange(6) for _ in range(cols)] for _ in range(brick_rows)]
    base = [(170, 74, 52), (150, 62, 45), (185, 96, 66), (128, 58, 48), (160, 88, 70),
            (196, 120, 84)]
    palettes = []
    for c in base:
        palettes += ramp([(0, tuple(v * 0.45 for v in c)), (0.6, c),
                          (1, tuple(min(255, v * 1.25) for v in c))])
    palettes += ramp([(0, (70, 68, 64)), (1, (190, 186, 176))])  # mortar: palette 6
    mortar = 6 * 256
    # Per column, for even and odd brick rows (odd rows offset by half a brick): the brick
    # column (cols = mortar) and the distance into the brick, 0..1 over the bevel.
    col_index, col_edge = [], []
    for parity in (0, 1):
        ci, ce = [], []
        for x in range(n):
            xx = (x + parity * bw // 2) % n
            mx = xx % bw
            ci.append(cols if mx < m else xx // bw)
            ce.append(max(0.0, min(1.0, min(mx - m + 1, bw - mx) / bevel)))
        col_index.append(ci)
        col_edge.append(ce)
    field = noise(n, 0, 0, 2)
    g = grain(n, 12)
    kd_rows, bump_rows = [], []
    for y in range(n):
        by, my = y // bh, y % bh
        ci, ce = col_index[by & 1], col_edge[by & 1]
        row_edge = max(0.0, min(1.0, min(my - m + 1, bh - my) / bevel))
        f, gr = field[y], g[y]
        if my < m:  # a horizontal mortar line
            kd_rows.append([mortar + int(fv * 170 + gv * 0.3) for fv, gv in zip(f, gr)])
            bump_rows.append([int(fv * 20) for fv in f])
            continue
        bases = [v * 256 for v in variant[by]] + [mortar]
        kd_rows.append([bases[c] + int(fv * 175 + gv * 0.3) for c, fv, gv in zip(ci, f, gr)])
        bump_rows.append([int(min(e, row_edge) * (150 + fv * 90 + gv * 0.06)) if c < cols
                          else int(fv * 20) for c, e, fv, gv in zip(ci, ce, f, gr)])
    save(os.path.join(d, "ground_bricks_kd.png"), n, 3, colour_rows(kd_rows, palettes))
    save(os.path.join(d, "ground_bricks_bump.png"), n, 1, [bytes(r) for r in bump_rows])


def checker(d, n):
    """Teal and cream checker, 8 x 8, with mottled noise and grain."""
    c = n // 8
    pal = ramp([(0, (10, 60, 70)), (0.7, (30, 150, 160)), (1, (90, 200, 200))]) + \
        ramp([(0, (120, 100, 70)), (0.7, (230, 215, 180)), (1, (255, 250, 230))])
    parity = [(x // c) & 1 for x in range(n)]
    field = noise(n, n // 3, n // 5, 2)
    g = grain(n, 21)
    rows = []
    for y in range(n):
        flip = (y // c) & 1
        rows.append([((p ^ flip) << 8) + int(fv * 200 + gv * 0.2)
                     for p, fv, gv in zip(parity, field[y], g[y])])
    save(os.path.join(d, "checker_kd.png"), n, 3, colour_rows(rows, pal))


def metal(d, n):
    """Brushed metal plates (4 x 4, dark seams): map_Kd, map_Ks with scratches, map_Ns with
    polished and rough patches."""
    plate = n // 4
    seam = max(1, round(4 * n / 1024))
    streak = value_noise(n, 4, 256 if n >= 256 else n, 31)
    g = grain(n, 32)
    blotch = noise(n, n // 2, n // 7)
    # Scratches: random short straight lines.
    scratch = [bytearray(n) for _ in range(n)]
    r = random.Random(33)
    for _ in range(400):
        x0, y0 = r.random() * n, r.random() * n
        a = r.random() * math.pi
        length = (0.03 + 0.1 * r.random()) * n
        for k in range(int(length)):
            x = int(x0 + k * math.cos(a)) % n
            y = int(y0 + k * math.sin(a)) % n
            scratch[y][x] = 1
    in_seam_x = [1 if x % plate < seam else 0 for x in range(n)]
    # map_Ns: rough (50) where the blotch noise is low, polished (240) where it is high.
    polish = [50 + max(0, min(190, int((i / 1000 - 0.42) * 1500))) for i in range(1001)]
    pal = ramp([(0, (40, 44, 50)), (0.5, (120, 126, 136)), (1, (200, 206, 214))])
    kd, ks, ns = [], [], []
    for y in range(n):
        sr, gr, br, sc = streak[y], g[y], blotch[y], scratch[y]
        if y % plate < seam:
            kd.append([20] * n)
            ks.append(bytes([30] * n))
            ns.append(bytes([10] * n))
            continue
        kd.append([20 if sx else int(40 + sv * 150 + gv * 0.25)
                   for sx, sv, gv in zip(in_seam_x, sr, gr)])
        ks.append(bytes([30 if sx else 255 if s else int(120 + sv * 100)
                         for sx, sv, s in zip(in_seam_x, sr, sc)]))
        ns.append(bytes([10 if sx or s else polish[int(bv * 1000)]
                         for sx, s, bv in zip(in_seam_x, sc, br)]))
    save(os.path.join(d, "metal_kd.png"), n, 3, colour_rows(kd, pal))
    save(os.path.join(d, "metal_ks.png"), n, 1, ks)
    save(os.path.join(d, "metal_ns.png"), n, 1, ns)


def emblem(d, n):
    """Decal: map_Kd of coloured rings and rays, shown only inside the decal's star-and-ring
    alpha (grey + alpha PNG)."""
    colours = [(230, 40, 40), (250, 170, 20), (250, 230, 60), (40, 170, 80), (30, 110, 220),
               (140, 60, 200)]
    pal = []
    for c in colours:
        pal += ramp([(0, tuple(v * 0.6 for v in c)), (1, c)], 64)
    half = n / 2
    dx2 = [((x + 0.5 - half) / half) ** 2 for x in range(n)]
    field = noise(n, n // 4, n // 9, 2)
    kd, decal = [], []
    edge = 2.5 / half
    xs = [(x + 0.5 - half) / half for x in range(n // 2)]
    two_pi, atan2 = 2 * math.pi, math.atan2

    def alpha(px, dy, rr):
        th = atan2(-dy, px) - math.pi / 2
        k = abs(((th * 5 / two_pi) % 1.0) - 0.5) * 2  # 1 at the star's points, 0 between
        star = 0.35 + 0.45 * k ** 1.5
        cov = max(min((star - rr) / edge + 0.5, 1.0), 0.0)
        ring = max(min((0.08 - abs(rr - 0.9)) / edge + 0.5, 1.0), 0.0)
        return int(255 * max(cov, ring) + 0.5)
    for y in range(n):
        dy = (y + 0.5 - half) / half
        dy2 = dy * dy
        kd.append([(int(math.sqrt(a + dy2) * 14) % 6) * 64 + int(fv * 63)
                   for a, fv in zip(dx2, field[y])])
        # The alpha is mirror-symmetric about the vertical axis: the left half, then mirrored.
        left = [alpha(px, dy, math.sqrt(px * px + dy2)) if px * px + dy2 < 1.0 else 0
                for px in xs]
        row = bytearray(b"\xff" * (2 * n))
        row[1::2] = bytes(left + left[::-1])
        decal.append(bytes(row))
    save(os.path.join(d, "emblem_kd.png"), n, 3, colour_rows(kd, pal))
    save(os.path.join(d, "emblem_decal.png"), n, 2, decal)


def stone(d, n):
    """Pillow-shaped stone tiles (8 x 8) with noise: map_Kd and a tangent-space normal map
    (+Y green) derived from the same height."""
    c = n // 8
    gap = max(1, round(5 * n / 1024))
    profile = []
    for p in range(n):
        t = (p % c - gap) / (c - 2 * gap)
        profile.append(0.0 if t < 0 or t > 1 else 1 - (2 * t - 1) ** 4)
    r = random.Random(41)
    tile_h = [[0.55 + 0.45 * r.random() for _ in range(8)] for _ in range(8)]
    tile_t = [[r.randrange(4) for _ in range(8)] for _ in range(8)]
    field = noise(n, n // 6, n // 2, 4)
    g = grain(n, 42)
    tx = [x // c for x in range(n)]
    height = []  # ints 0..1000
    for y in range(n):
        py, th = profile[y], tile_h[y // c]
        height.append([int(1000 * (0.78 * px * py * th[t] + 0.22 * fv))
                       for px, t, fv in zip(profile, tx, field[y])])
    # Normal map: n = normalize(-dh/du, -dh/dv, 1), dh/du and dh/dv quantised to 64 levels.
    q = 64
    strength = 2.2 * n / 1024 / 1000  # slope per height unit per pixel
    lut = []
    for i in range(-1000, 1001):
        s = max(-1.0, min(1.0, i * strength * 8))
        lut.append(int(round((s + 1) * (q - 1) / 2)))
    lut_x = [v * q for v in lut]
    normals = []
    for qx in range(q):
        for qy in range(q):
            nx, ny = (2 * qx / (q - 1) - 1) * 0.6, (2 * qy / (q - 1) - 1) * 0.6
            ln = math.sqrt(nx * nx + ny * ny + 1)
            normals.append(bytes(int(round(255 * (0.5 * v / ln + 0.5))) for v in (nx, ny, 1.0)))
    norm_rows, kd_rows = [], []
    pal = []
    for base in [(120, 112, 100), (105, 110, 118), (135, 120, 96), (96, 92, 88)]:
        pal += ramp([(0, (25, 22, 20)), (0.55, base), (1, tuple(min(255, v * 1.5) for v in base))])
    for y in range(n):
        h = height[y]
        up, down = height[(y - 1) % n], height[(y + 1) % n]
        left, right = h[-1:] + h[:-1], h[1:] + h[:1]
        # -dh/du = left - right (u grows to the right); -dh/dv = down - up (v grows upward).
        norm_rows.append([lut_x[a - b + 1000] + lut[e - f + 1000]
                          for a, b, e, f in zip(left, right, down, up)])
        tt = tile_t[y // c]
        kd_rows.append([(tt[t] << 8) + (hv * 190) // 1000 + gv // 5
                        for t, hv, gv in zip(tx, h, g[y])])
    save(os.path.join(d, "stone_norm.png"), n, 3, colour_rows(norm_rows, normals))
    save(os.path.join(d, "stone_kd.png"), n, 3, colour_rows(kd_rows, pal))


def polka(d, n):
    """Coloured dots on a hexagonal lattice over a pale mottled background."""
    c = n // 8
    rad2 = (0.36 * c) ** 2
    r = random.Random(51)
    colours = [(220, 60, 90), (60, 120, 220), (250, 190, 40), (70, 180, 110), (150, 80, 200)]
    pal = ramp([(0, (200, 190, 160)), (1, (250, 245, 230))], 64)
    for col in colours:
        pal += ramp([(0, tuple(v * 0.7 for v in col)), (1, col)], 64)
    dot_colour = [[1 + r.randrange(len(colours)) for _ in range(8)] for _ in range(8)]
    cell_x, dist_x = [], []
    for parity in (0, 1):
        cx, dx = [], []
        for x in range(n):
            xx = (x + parity * c // 2) % n
            cx.append(xx // c)
            dx.append((xx % c + 0.5 - c / 2) ** 2)
        cell_x.append(cx)
        dist_x.append(dx)
    field = noise(n, n // 8, n // 3)
    rows = []
    for y in range(n):
        row_cell = y // c
        dy2 = (y % c + 0.5 - c / 2) ** 2
        colour = dot_colour[row_cell]
        cx, dx = cell_x[row_cell & 1], dist_x[row_cell & 1]
        rows.append([(colour[k] << 6 if d2 + dy2 < rad2 else 0) + int(fv * 63)
                     for k, d2, fv in zip(cx, dx, field[y])])
    save(os.path.join(d, "polka_kd.png"), n, 3, colour_rows(rows, pal))


def marble(d, n):
    """Green-veined white marble: sharpened sine bands displaced by fractal noise."""
    period = 4096
    veins = [int(round(255 * (1 - abs(math.sin(math.pi * i / period)) ** 0.25)))
             for i in range(period)]
    pal = ramp([(0, (236, 234, 226)), (0.6, (200, 205, 196)), (0.85, (90, 130, 110)),
                (1, (30, 70, 55))])
    field = noise(n, n // 5, n // 11)
    fx = [x * 3 * period // n for x in range(n)]  # 3 bands across, 2 down: tileable
    rows = []
    for y in range(n):
        fy = y * 2 * period // n
        rows.append([veins[(a + fy + int(fv * 6 * period)) % period]
                     for a, fv in zip(fx, field[y])])
    save(os.path.join(d, "marble_kd.png"), n, 3, colour_rows(rows, pal))


def leaves(d, n):
    """A sprig: a curved stem with eight pointed leaves. leaf_d.png is the coverage (grey, soft
    1.5-pixel edge), leaf_kd.png the colour (veined greens; the stem brown)."""
    mask = [bytearray(n) for _ in range(n)]
    kd = [bytearray([0]) * n for _ in range(n)]  # palette index; 0 = background green
    pal = ramp([(0, (40, 80, 30)), (1, (40, 80, 30))], 1)  # 0: background (for mip-mapping)
    for base in [(50, 110, 35), (70, 130, 40), (40, 95, 45), (90, 125, 35)]:
        pal += ramp([(0, tuple(v * 0.55 for v in base)), (0.8, base),
                     (1, tuple(min(255, v * 1.6) for v in base))], 60)
    pal += ramp([(0, (70, 50, 25)), (1, (120, 90, 50))], 15)  # 241..255: stem
    edge = 1.5

    def stem_point(t):  # t 0..1 from the bottom; image coordinates (y down)
        return (n * (0.5 + 0.06 * math.sin(3.0 * t)), n * (0.98 - 0.78 * t))

    r = random.Random(61)
    # Stem: discs along the curve.
    width = 0.012 * n
    for k in range(400):
        sx, sy = stem_point(k / 399)
        for y in range(max(0, int(sy - width) - 1), min(n, int(sy + width) + 2)):
            for x in range(max(0, int(sx - width) - 1), min(n, int(sx + width) + 2)):
                dd = math.hypot(x + 0.5 - sx, y + 0.5 - sy)
                cov = max(min((width - dd) / edge + 0.5, 1.0), 0.0)
                if cov > mask[y][x] / 255:
                    mask[y][x] = int(255 * cov + 0.5)
                    kd[y][x] = 241 + min(14, int(dd / width * 14))
    # Leaves: (attachment point on the stem, angle from vertical, length), tip leaf last.
    specs = []
    for i in range(7):
        t = 0.12 + 0.11 * i
        side = 1 if i % 2 else -1
        specs.append((t, side * (0.75 + 0.25 * r.random()), (0.36 - 0.02 * i) * n))
    specs.append((1.0, 0.05, 0.26 * n))
    for li, (t, angle, length) in enumerate(specs):
        x0, y0 = stem_point(t)
        ax, ay = math.sin(angle), -math.cos(angle)  # leaf axis, image coordinates
        half_w = 0.22 * length
        pbase = 1 + 60 * (li % 4)
        x1, y1 = x0 + ax * length, y0 + ay * length
        xmin = max(0, int(min(x0, x1) - half_w) - 2)
        xmax = min(n, int(max(x0, x1) + half_w) + 3)
        ymin = max(0, int(min(y0, y1) - half_w) - 2)
        ymax = min(n, int(max(y0, y1) + half_w) + 3)
        for y in range(ymin, ymax):
            my, kr = mask[y], kd[y]
            ry = y + 0.5 - y0
            for x in range(xmin, xmax):
                rx = x + 0.5 - x0
                s = (rx * ax + ry * ay) / length   # along the leaf, 0 at the base
                if s <= 0 or s >= 1:
                    continue
                b = abs(rx * ay - ry * ax)         # across, pixels
                w = half_w * 2.6 * math.sqrt(s) * (1 - s)
                cov = (w - b) / edge + 0.5
                if cov <= 0:
                    continue
                cov = 1.0 if cov > 1 else cov
                if cov * 255 >= my[x]:
                    my[x] = int(255 * cov + 0.5)
                    # Shade: lighter towards the base, a pale midrib, paler side veins.
                    shade = 0.75 - 0.35 * s
                    if b < 0.01 * length + 0.7:
                        shade = 0.98
                    elif ((s * 10 - b / length * 8) % 1.0) < 0.09:
                        shade = 0.9
                    kr[x] = pbase + int(59 * shade)
    save(os.path.join(d, "leaf_d.png"), n, 1, [bytes(row) for row in mask])
    save(os.path.join(d, "leaf_kd.png"), n, 3, colour_rows(kd, pal))


# --------------------------------------------------------------------------------------------
# Geometry.


def rot_y(v, a):
    x, y, z = v
    c, s = math.cos(a), math.sin(a)
    return (c * x + s * z, y, -s * x + c * z)


def add(*vs):
    return tuple(sum(c) for c in zip(*vs))


def mul(v, k):
    return tuple(c * k for c in v)


def box(obj, name, material, center, half, angle):
    """A cube turned by `angle` about +Y; each face has uv 0..1, upright, wound outward."""
    for fi, (nrm, up) in enumerate([((0, 0, 1), (0, 1, 0)), ((0, 0, -1), (0, 1, 0)),
                                    ((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 1, 0)),
                                    ((0, 1, 0), (0, 0, -1)), ((0, -1, 0), (0, 0, 1))]):
        right = (up[1] * nrm[2] - up[2] * nrm[1], up[2] * nrm[0] - up[0] * nrm[2],
                 up[0] * nrm[1] - up[1] * nrm[0])  # up x n, so that right x up = n
        nrm, up, right = (rot_y(v, angle) for v in (nrm, up, right))
        c = add(center, mul(nrm, half))
        r, u = mul(right, half), mul(up, half)
        obj.quad(f"{name}_f{fi}", material, [add(c, mul(r, -1), mul(u, -1)), add(c, r, mul(u, -1)),
                                             add(c, r, u), add(c, mul(r, -1), u)])


def upright_quad(obj, name, material, bottom_center, width, height, angle, tilt=0.0):
    """A width x height quad standing on bottom_center, facing +Z turned by `angle` about +Y
    and leaning back by `tilt` (radians) about its bottom edge."""
    right = rot_y((1, 0, 0), angle)
    up = rot_y((0, math.cos(tilt), -math.sin(tilt)), angle)
    a = add(bottom_center, mul(right, -width / 2))
    b = add(bottom_center, mul(right, width / 2))
    obj.quad(name, material, [a, b, add(b, mul(up, height)), add(a, mul(up, height))])


MATERIALS = """# Generated by tools/make_textured_scene.py: a benchmark scene for texture filtering.

newmtl ground
Kd 0.9 0.9 0.9
Ks 0.04 0.04 0.04
Ns 30
illum 2
map_Kd -s {tiles} {tiles} textures/ground_bricks_kd.png
bump -s {tiles} {tiles} -bm 0.02 textures/ground_bricks_bump.png

newmtl checker
Kd 1 1 1
illum 1
map_Kd textures/checker_kd.png

newmtl emblem
Kd 0.55 0.42 0.3
illum 1
map_Kd textures/emblem_kd.png
decal textures/emblem_decal.png

newmtl metal
Kd 0.35 0.35 0.35
Ks 0.5 0.5 0.5
Ns 300
illum 2
map_Kd textures/metal_kd.png
map_Ks textures/metal_ks.png
map_Ns textures/metal_ns.png

newmtl stone
Kd 0.9 0.9 0.9
Ks 0.08 0.08 0.08
Ns 60
illum 2
map_Kd textures/stone_kd.png
norm textures/stone_norm.png

newmtl polka
Kd 1 1 1
illum 1
map_Kd -s 2 2 textures/polka_kd.png

newmtl marble
Kd 0.9 0.9 0.9
Ks 0.05 0.05 0.05
Ns 300
illum 2
map_Kd textures/marble_kd.png

newmtl leaf
Kd 1 1 1
illum 1
map_Kd textures/leaf_kd.png
map_d textures/leaf_d.png
"""

GRID_MATERIALS = ["checker", "emblem", "metal", "stone", "polka", "marble"]


def geometry(scale):
    """The OBJ text and the ground's tile count."""
    obj = Obj("textured.mtl")
    obj.lines[0] = "# Generated by tools/make_textured_scene.py"
    rows = 4 * scale
    cols = 5
    spacing = 2.6
    z_far = 3.0 - spacing * (rows - 1)
    # Ground: from in front of the camera to well behind the last row; 4 units per tile.
    size = 4.0 * math.ceil((2 * max(48.0, 30.0 - z_far)) / 4.0)
    obj.grid("ground", "ground", size, 8)
    r = random.Random(7)
    centres = []
    for row in range(rows):
        for col in range(cols):
            x = (col - (cols - 1) / 2) * spacing
            z = 3.0 - spacing * row
            mat = GRID_MATERIALS[(col + 2 * row) % len(GRID_MATERIALS)]
            shape = (col + row) % 3
            name = f"{mat}_{row}_{col}"
            if shape == 0:
                obj.sphere(name, mat, (x, 0.9, z), 0.9)
            elif shape == 1:
                box(obj, name, mat, (x, 0.8, z), 0.8, r.uniform(-0.6, 0.6))
            else:
                upright_quad(obj, name, mat, (x, 0.0, z), 1.8, 1.8, r.uniform(-0.4, 0.4))
            centres.append((x, z))
    # Foliage: sprigs standing on the ground between, in front of and behind the grid ...
    for i in range(100 * scale):
        for _ in range(20):
            x, z = r.uniform(-8.5, 8.5), r.uniform(z_far - 4.0, 10.0)
            if all((x - cx) ** 2 + (z - cz) ** 2 > 1.3 ** 2 for cx, cz in centres):
                break
        h = r.uniform(0.8, 2.2)
        upright_quad(obj, f"sprig_{i}", "leaf", (x, 0.0, z), h, h, r.uniform(-1.0, 1.0))
    # ... and a canopy of tilted sprigs above it, placed up-sun of the grid (the sun comes from
    # -x, +y, +z) so that their cut-out shadows dapple it.
    for i in range(40 * scale):
        x, z = r.uniform(-11.0, 1.0), r.uniform(z_far + 4.0, 9.0)
        h = r.uniform(1.6, 2.6)
        upright_quad(obj, f"canopy_{i}", "leaf", (x, r.uniform(5.0, 6.0), z), h, h,
                     r.uniform(-math.pi, math.pi), r.uniform(0.9, 1.3))
    return obj.text(), int(size / 4)


SCENE = """# Generated by tools/make_textured_scene.py: a benchmark scene for texture filtering.
# A brick ground (map_Kd + bump, tiled) seen at a grazing angle, so lookups minify in the
# distance; spheres, boxes and panels in six textured materials (decal, map_Ks + map_Ns, norm);
# {sprigs} leaf cut-outs (map_d) that camera and shadow rays pass through; a low sun.
obj = "textured.obj"
[camera]
from = [0.0, 4.2, 16.0]
to = [0.0, 0.3, -5.0]
fov = 50.0
[render]
width = 512
height = 512
spp = 16
max_depth = 8
[environment]
color = [0.22, 0.27, 0.36]
[[light]]
type = "directional"
direction = [0.55, -0.6, -0.58]
color = [1.0, 0.95, 0.85]
intensity = 4.0
[output]
file = "textured.exr"
preview = "textured.png"
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("output_dir")
    ap.add_argument("--scale", type=int, default=1,
                    help="multiplies the number of objects and foliage quads (default 1)")
    ap.add_argument("--size", type=int, default=1024,
                    help="texture width and height in pixels, a multiple of 64 (default 1024)")
    args = ap.parse_args()
    if args.scale < 1:
        ap.error("--scale must be at least 1")
    if args.size < 64 or args.size % 64:
        ap.error("--size must be a positive multiple of 64")
    out = args.output_dir
    tex = os.path.join(out, "textures")
    os.makedirs(tex, exist_ok=True)
    start = time.time()
    for make in (bricks, checker, metal, emblem, stone, polka, marble, leaves):
        make(tex, args.size)
    text, tiles = geometry(args.scale)
    write(os.path.join(out, "textured.obj"), text)
    write(os.path.join(out, "textured.mtl"), MATERIALS.format(tiles=tiles))
    write(os.path.join(out, "textured.toml"), SCENE.format(sprigs=140 * args.scale))
    print(f"wrote {out}: {len(os.listdir(tex))} textures of {args.size}x{args.size}, "
          f"{time.time() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
