#!/usr/bin/env python3
"""Writes the golden suite's scenes of the OBJ/MTL spec's own examples, as our own files:
- scenes/maya-cube: a unit cube the way Maya exports it (one shared-corner `v` list, a `vt`
  cross layout of 14 coordinates, one `vn` per face corner, `g pCube1`, `usemtl`), textured so
  that the vt and vn both show;
- scenes/six-material-cube: the spec's cube whose six faces carry six materials through
  `g`/`usemtl`, with the master.mtl they name;
- scenes/material-gallery: the spec's example materials 1-9 and 13 (obj-mtl-spec.md §2.11),
  nine spheres and the frosted window (a textured pane, since map_d needs vt).
The checker texture is copied from scenes/textured-square/textures.
"""
import os
import shutil

from scene_geometry import uv_sphere

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes")


def write(path, lines):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def checker(folder):
    os.makedirs(os.path.join(folder, "textures"), exist_ok=True)
    shutil.copyfile(os.path.join(ROOT, "textured-square", "textures", "checker.png"),
                    os.path.join(folder, "textures", "checker.png"))


def maya_cube():
    folder = os.path.join(ROOT, "maya-cube")
    checker(folder)
    v = [(-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (-0.5, 0.5, 0.5), (0.5, 0.5, 0.5),
         (-0.5, 0.5, -0.5), (0.5, 0.5, -0.5), (-0.5, -0.5, -0.5), (0.5, -0.5, -0.5)]
    # Maya's default cube unwrap: a vertical strip of four faces plus two side wings.
    vt = [(0.375, 0.0), (0.625, 0.0), (0.375, 0.25), (0.625, 0.25), (0.375, 0.5), (0.625, 0.5),
          (0.375, 0.75), (0.625, 0.75), (0.375, 1.0), (0.625, 1.0), (0.875, 0.0), (0.875, 0.25),
          (0.125, 0.0), (0.125, 0.25)]
    normals = {"front": (0, 0, 1), "top": (0, 1, 0), "back": (0, 0, -1), "bottom": (0, -1, 0),
               "right": (1, 0, 0), "left": (-1, 0, 0)}
    # (vertex, texture vertex) per corner, counter-clockwise seen from outside.
    faces = [("front", [(1, 1), (2, 2), (4, 4), (3, 3)]),
             ("top", [(3, 3), (4, 4), (6, 6), (5, 5)]),
             ("back", [(5, 5), (6, 6), (8, 8), (7, 7)]),
             ("bottom", [(7, 7), (8, 8), (2, 10), (1, 9)]),
             ("right", [(2, 2), (8, 11), (6, 12), (4, 4)]),
             ("left", [(7, 13), (1, 1), (3, 3), (5, 14)])]
    lines = ["# A unit cube as Maya writes it: v, vt (Maya's cross unwrap), one vn per corner.",
             "# Written for illum's golden suite (tools/make_suite_scenes.py).",
             "mtllib maya-cube.mtl", "g default"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for (x, y, z) in v]
    lines += [f"vt {a:.6f} {b:.6f}" for (a, b) in vt]
    for name, _ in faces:
        n = normals[name]
        lines += [f"vn {n[0]:.6f} {n[1]:.6f} {n[2]:.6f}"] * 4
    lines += ["s off", "g pCube1", "usemtl initialShadingGroup"]
    for i, (_, corners) in enumerate(faces):
        lines.append("f " + " ".join(f"{p}/{t}/{4 * i + k + 1}" for k, (p, t) in
                                     enumerate(corners)))
    write(os.path.join(folder, "maya-cube.obj"), lines)
    write(os.path.join(folder, "maya-cube.mtl"),
          ["# Maya's default shading group, with a checker so that the vt show.",
           "newmtl initialShadingGroup", "illum 4", "Kd 0.80 0.80 0.80", "Ka 0 0 0",
           "Tf 1 1 1", "Ni 1", "map_Kd textures/checker.png"])
    write(os.path.join(folder, "maya-cube.toml"),
          ["# The Maya-style cube (v/vt/vn) under a sky and a sun, three faces in view.",
           'obj = "maya-cube.obj"', "[camera]", "from = [1.6, 1.3, 2.2]", "to = [0.0, 0.0, 0.0]",
           "fov = 35.0", "[render]", "width = 256", "height = 256", "spp = 16", "max_depth = 6",
           "[environment]", "color = [0.35, 0.4, 0.5]", "[[light]]", 'type = "directional"',
           "direction = [-0.4, -1.0, -0.6]", "intensity = 2.5", "[output]",
           'file = "maya-cube.exr"'])


def six_material_cube():
    folder = os.path.join(ROOT, "six-material-cube")
    v = [(0, 2, 2), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 0), (0, 0, 0), (2, 0, 0), (2, 2, 0)]
    faces = [("front", "red", [1, 2, 3, 4]), ("back", "blue", [8, 7, 6, 5]),
             ("right", "green", [4, 3, 7, 8]), ("top", "gold", [5, 1, 4, 8]),
             ("left", "orange", [5, 6, 2, 1]), ("bottom", "purple", [2, 6, 7, 3])]
    lines = ["# The spec's 2-unit cube, each face its own group and material from master.mtl.",
             "# Written for illum's golden suite (tools/make_suite_scenes.py).",
             "mtllib master.mtl"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for (x, y, z) in v]
    for group, material, idx in faces:
        lines += [f"g {group} cube", f"usemtl {material}", "f " + " ".join(map(str, idx))]
    write(os.path.join(folder, "six-material-cube.obj"), lines)
    colours = {"red": "0.8 0.1 0.1", "blue": "0.1 0.15 0.8", "green": "0.1 0.7 0.15",
               "gold": "0.85 0.65 0.1", "orange": "0.9 0.4 0.05", "purple": "0.5 0.1 0.7"}
    mtl = ["# The six materials of the six-material cube, Lambert (illum 1)."]
    for name, kd in colours.items():
        mtl += ["", f"newmtl {name}", f"Ka {kd}", f"Kd {kd}", "illum 1"]
    write(os.path.join(folder, "master.mtl"), mtl)
    write(os.path.join(folder, "six-material-cube.toml"),
          ["# The six-material cube seen from its front-right-top corner (golden case",
           "# six-material-cube); six-material-cube-back looks from the opposite corner.",
           'obj = "six-material-cube.obj"', "[camera]", "from = [5.0, 4.2, 6.0]",
           "to = [1.0, 1.0, 1.0]", "fov = 35.0", "[render]", "width = 256", "height = 256",
           "spp = 16", "max_depth = 4", "[environment]", "color = [0.6, 0.6, 0.6]", "[[light]]",
           'type = "directional"', "direction = [-0.3, -1.0, -0.5]", "intensity = 1.5",
           "[output]", 'file = "six-material-cube.exr"'])


GALLERY = [
    (1, "neon_green", "Kd 0.0 1.0 0.0\nillum 0"),
    (2, "flat_green", "Ka 0.0 1.0 0.0\nKd 0.0 1.0 0.0\nillum 1"),
    (3, "diss_green", "Ka 0.0 1.0 0.0\nKd 0.0 1.0 0.0\nd 0.8\nillum 1"),
    (4, "shiny_green", "Ka 0.0 1.0 0.0\nKd 0.0 1.0 0.0\nKs 1.0 1.0 1.0\nNs 200\nillum 1"),
    (5, "green_mirror", "Ka 0.0 1.0 0.0\nKd 0.0 1.0 0.0\nKs 0.0 1.0 0.0\nNs 200\nillum 3"),
    (6, "fake_windsh", "Ka 0.0 0.0 0.0\nKd 0.0 0.0 0.0\nKs 0.9 0.9 0.9\nd 0.1\nNs 200\nillum 4"),
    (7, "fresnel_blu", "Ka 0.0 0.0 0.0\nKd 0.0 0.0 0.0\nKs 0.62 0.88 0.14\nNs 200\nillum 5"),
    (8, "real_windsh",
     "Ka 0.0 0.0 0.0\nKd 0.0 0.0 0.0\nKs 0.0 0.0 0.0\nTf 1.0 1.0 1.0\nNs 200\nNi 1.2\nillum 6"),
    (9, "fresnel_win",
     "Ka 0.0 0.0 1.0\nKd 0.0 0.0 1.0\nKs 0.62 0.88 0.14\nTf 1.0 1.0 1.0\nNs 200\nNi 1.2\n"
     "illum 7"),
    (13, "frost_wind",
     "Ka 0.2 0.2 0.2\nKd 0.6 0.6 0.6\nKs 0.1 0.1 0.1\nd 1\nNs 200\nillum 2\n"
     "map_d -mm 0.2 0.8 textures/checker.png"),
]


def material_gallery():
    folder = os.path.join(ROOT, "material-gallery")
    checker(folder)
    lines = ["# The OBJ/MTL spec's example materials 1-9 and 13 (docs/obj-mtl-spec.md §2.11):",
             "# back row 1-5, front row 6-9 and the frosted window (13), a textured pane.",
             "# Written by tools/make_suite_scenes.py.", "mtllib material-gallery.mtl", ""]
    # A grey floor and back wall.
    lines += ["g floor", "usemtl floor", "v -4 0 3", "v 4 0 3", "v 4 0 -2", "v -4 0 -2",
              "f -4 -3 -2 -1", "g wall", "usemtl floor", "v -4 0 -2", "v 4 0 -2", "v 4 3 -2",
              "v -4 3 -2", "f -4 -3 -2 -1", ""]
    for i, (number, name, _) in enumerate(GALLERY):
        row, col = (0, i) if i < 5 else (1, i - 5)
        x = -2.0 + col * 1.0 + (0.5 if row == 1 else 0.0) - (0.25 if row == 1 else 0.0)
        z = -0.6 + row * 1.3
        lines += [f"o example{number}", f"g {name}", f"usemtl {name}"]
        if number == 13:
            lines += ["s off"]
            lines += [f"v {x - 0.4:.6f} 0.0 {z:.6f}", f"v {x + 0.4:.6f} 0.0 {z:.6f}",
                      f"v {x + 0.4:.6f} 0.8 {z:.6f}", f"v {x - 0.4:.6f} 0.8 {z:.6f}",
                      "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1", "f -4/-4 -3/-3 -2/-2 -1/-1", ""]
            continue
        verts, faces = uv_sphere((x, 0.4, z), 0.4, segments=32, rings=16)
        lines += ["s 1"] + [f"v {a:.6f} {b:.6f} {c:.6f}" for (a, b, c) in verts]
        lines += ["f " + " ".join(str(k - len(verts) - 1) for k in f) for f in faces]
        lines.append("")
    write(os.path.join(folder, "material-gallery.obj"), lines)
    mtl = ["# The spec's example materials (obj-mtl-spec.md §2.11), numbered as there.", "",
           "newmtl floor", "Kd 0.5 0.5 0.5", "illum 1"]
    for number, name, body in GALLERY:
        mtl += ["", f"# example {number}", f"newmtl {name}"] + body.split("\n")
    write(os.path.join(folder, "material-gallery.mtl"), mtl)
    write(os.path.join(folder, "material-gallery.toml"),
          ["# The spec's example materials 1-9 and 13, lit by a quad light and a dim sky.",
           'obj = "material-gallery.obj"', "[camera]", "from = [0.0, 2.2, 5.5]",
           "to = [0.0, 0.45, 0.0]", "fov = 34.0", "[render]", "width = 320", "height = 160",
           "spp = 32", "max_depth = 12", "[environment]", "color = [0.25, 0.3, 0.4]",
           "[[light]]", 'type = "quad"', "corner = [-1.5, 3.5, -0.5]", "edge1 = [3.0, 0.0, 0.0]",
           "edge2 = [0.0, 0.0, 1.5]", "intensity = 6.0", "[output]",
           'file = "material-gallery.exr"'])


if __name__ == "__main__":
    maya_cube()
    six_material_cube()
    material_gallery()
