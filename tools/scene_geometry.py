"""Geometry shared by the scene generators in tools/ (our own code, no external data)."""
import math


def uv_sphere(center, radius, segments=48, rings=24):
    """A UV sphere without texture coordinates: (positions, faces as 1-based index lists).
    Poles are single vertices; faces wind counter-clockwise seen from outside."""
    cx, cy, cz = center
    verts = [(cx, cy + radius, cz)]
    for r in range(1, rings):
        th = math.pi * r / rings
        for s in range(segments):
            ph = 2 * math.pi * s / segments
            verts.append((cx + radius * math.sin(th) * math.cos(ph), cy + radius * math.cos(th),
                          cz - radius * math.sin(th) * math.sin(ph)))
    verts.append((cx, cy - radius, cz))

    def ring(r, s):
        return 2 + (r - 1) * segments + (s % segments)
    bottom = 2 + (rings - 1) * segments
    faces = [[1, ring(1, s), ring(1, s + 1)] for s in range(segments)]
    for r in range(1, rings - 1):
        for s in range(segments):
            faces.append([ring(r, s), ring(r + 1, s), ring(r + 1, s + 1), ring(r, s + 1)])
    faces += [[ring(rings - 1, s), bottom, ring(rings - 1, s + 1)] for s in range(segments)]
    return verts, faces
