#!/usr/bin/env python3
"""Renders a peer-benchmark scene with Mitsuba 3 (variant llvm_ad_rgb) and writes an EXR.

Run it with the venv made by bench/peers/install_mitsuba.sh, with DRJIT_LIBLLVM_PATH set as
that script prints. Not part of ctest or CI; bench/peer_bench.sh calls it.

Scenes (built as Python dicts and given to mi.load_dict):
  cornell    --obj (default: the corpus CornellBox-Original.obj) with its MTL. Mitsuba's OBJ
             loader ignores materials, so the OBJ is split per `usemtl` into temporary OBJ files;
             each part gets a two-sided `diffuse` BSDF with the MTL's Kd, and an `area` emitter
             with radiance Ke when Ke > 0.
  armadillo  --obj (default /tmp/armadillo-1m.obj) as one shape, two-sided `diffuse` 0.8, under
             a `constant` environment of radiance 1.

What is held equal to illum: the camera (--from/--to/--up/--fov, vertical field of view, pinhole),
the resolution, samples per pixel, path depth (Mitsuba's max_depth counts path segments with the
camera ray included, as illum's render.max_depth does), a box pixel filter, two-sided Lambertian
surfaces (illum shades both sides), one-sided emitters on the counter-clockwise side, and facet
normals for faces without `vn` (illum smooths only inside OBJ smoothing groups). Russian roulette
is Mitsuba's default (from depth 5). The sampler is `independent` unless --sampler stratified.

Prints one line of JSON: import_s (import mitsuba + set_variant), prepare_s (splitting the OBJ,
cornell only), load_s (mi.load_dict: OBJ parse and acceleration structure), render_s (mi.render
until the image is evaluated, JIT compilation included), write_s (EXR) and total_s.
"""

import argparse
import json
import os
import shutil
import sys
import tempfile
import time

T0 = time.perf_counter()

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
DEFAULT_CORNELL = os.path.normpath(
    os.path.join(REPO, "..", "shared", "corpus", "cornell", "CornellBox-Original.obj"))
DEFAULT_ARMADILLO = "/tmp/armadillo-1m.obj"


def vec3(text):
    parts = [float(x) for x in text.split(",")]
    if len(parts) != 3:
        raise argparse.ArgumentTypeError("expected x,y,z")
    return parts


def resolution(text):
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError("expected WxH") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError("expected positive WxH")
    return w, h


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scene", choices=["cornell", "armadillo"])
    p.add_argument("--obj", help="input OBJ (default depends on the scene)")
    p.add_argument("--out", required=True, help="output EXR")
    p.add_argument("--from", dest="origin", type=vec3, default=[0.0, 1.0, 3.5])
    p.add_argument("--to", dest="target", type=vec3, default=[0.0, 1.0, 0.0])
    p.add_argument("--up", type=vec3, default=[0.0, 1.0, 0.0])
    p.add_argument("--fov", type=float, default=40.0, help="vertical field of view, degrees")
    p.add_argument("--res", type=resolution, default=(512, 512), help="WxH (default 512x512)")
    p.add_argument("--spp", type=int, help="samples per pixel (cornell 64, armadillo 16)")
    p.add_argument("--max-depth", type=int, help="path segments (cornell 8, armadillo 16)")
    p.add_argument("--sampler", choices=["independent", "stratified"], default="independent")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--smooth-normals", action="store_true",
                   help="let Mitsuba make smooth vertex normals for faces without vn "
                        "(default: facet normals, as illum does outside smoothing groups)")
    p.add_argument("--variant", default="llvm_ad_rgb")
    p.add_argument("--robust", action="store_true",
                   help="Embree's robust (watertight) traversal, as illum always uses; Mitsuba's "
                        "default is off (scene parameter embree_use_robust_intersections)")
    a = p.parse_args(argv)
    cornell = a.scene == "cornell"
    a.obj = os.path.abspath(a.obj or (DEFAULT_CORNELL if cornell else DEFAULT_ARMADILLO))
    a.spp = a.spp if a.spp is not None else (64 if cornell else 16)
    a.max_depth = a.max_depth if a.max_depth is not None else (8 if cornell else 16)
    return a


# ---------------------------------------------------------------------------------------------
# OBJ split per usemtl, MTL Kd/Ke


def strip_comment(line):
    i = line.find("#")
    return line if i < 0 else line[:i]


def parse_mtl(path):
    """{material name: {"Kd": [r,g,b], "Ke": [r,g,b]}}; only what the benchmark uses."""
    mats, cur = {}, None
    with open(path, encoding="utf-8", errors="replace") as f:
        for raw in f:
            tok = strip_comment(raw).split()
            if not tok:
                continue
            key = tok[0]
            if key == "newmtl":
                cur = " ".join(tok[1:])
                mats[cur] = {"Kd": [0.8, 0.8, 0.8], "Ke": [0.0, 0.0, 0.0]}
            elif cur is not None and key in ("Kd", "Ke") and len(tok) >= 2:
                vals = [float(x) for x in tok[1:4]]
                if len(vals) == 1:
                    vals *= 3
                mats[cur][key] = vals
    return mats


def split_obj(path, outdir):
    """Writes one OBJ per material into outdir with its own re-indexed v/vt/vn; faces are
    fanned into triangles. Returns ([(material name or None, part path)], [mtllib paths])."""
    pos, tex, nrm = [], [], []
    parts = {}  # material -> list of triangles, each 3 (v, vt, vn) absolute 0-based (or -1)
    order = []
    mtllibs = []
    cur = None
    base = os.path.dirname(path)

    def resolve(idx, count):
        i = int(idx)
        return i - 1 if i > 0 else count + i

    with open(path, encoding="utf-8", errors="replace") as f:
        for raw in f:
            tok = strip_comment(raw).split()
            if not tok:
                continue
            key = tok[0]
            if key == "v":
                pos.append(tok[1:4])
            elif key == "vt":
                tex.append(tok[1:3])
            elif key == "vn":
                nrm.append(tok[1:4])
            elif key == "usemtl":
                cur = " ".join(tok[1:]) or None
            elif key == "mtllib":
                mtllibs += [os.path.join(base, t) for t in tok[1:]]
            elif key == "f" and len(tok) >= 4:
                corners = []
                for c in tok[1:]:
                    s = c.split("/")
                    v = resolve(s[0], len(pos))
                    vt = resolve(s[1], len(tex)) if len(s) > 1 and s[1] else -1
                    vn = resolve(s[2], len(nrm)) if len(s) > 2 and s[2] else -1
                    corners.append((v, vt, vn))
                if cur not in parts:
                    parts[cur] = []
                    order.append(cur)
                for k in range(1, len(corners) - 1):
                    parts[cur].append((corners[0], corners[k], corners[k + 1]))

    written = []
    for n, mat in enumerate(order):
        tris = parts[mat]
        # A part keeps vt/vn only when every corner has them (OBJ faces cannot mix).
        use_vt = all(c[1] >= 0 for t in tris for c in t)
        use_vn = all(c[2] >= 0 for t in tris for c in t)
        remap = {}
        lines_v, lines_f = [], []
        for t in tris:
            idx = []
            for v, vt, vn in t:
                k = (v, vt if use_vt else -1, vn if use_vn else -1)
                if k not in remap:
                    remap[k] = len(remap) + 1
                    lines_v.append("v " + " ".join(pos[v]))
                    if use_vt:
                        lines_v.append("vt " + " ".join(tex[vt]))
                    if use_vn:
                        lines_v.append("vn " + " ".join(nrm[vn]))
                idx.append(remap[k])
            if use_vt and use_vn:
                lines_f.append("f " + " ".join(f"{i}/{i}/{i}" for i in idx))
            elif use_vt:
                lines_f.append("f " + " ".join(f"{i}/{i}" for i in idx))
            elif use_vn:
                lines_f.append("f " + " ".join(f"{i}//{i}" for i in idx))
            else:
                lines_f.append("f " + " ".join(str(i) for i in idx))
        out = os.path.join(outdir, f"part{n:03d}.obj")
        with open(out, "w", encoding="utf-8") as f:
            f.write("\n".join(lines_v + lines_f) + "\n")
        written.append((mat, out))
    return written, mtllibs


# ---------------------------------------------------------------------------------------------
# Scene dicts


def rgb(value):
    return {"type": "rgb", "value": list(value)}


def lambert(kd):
    # illum's Lambert shades both sides; Mitsuba's diffuse only the front, hence twosided.
    return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": rgb(kd)}}


def common(mi, a):
    w, h = a.res
    return {
        "type": "scene",
        "embree_use_robust_intersections": a.robust,
        "integrator": {"type": "path", "max_depth": a.max_depth},
        "sensor": {
            "type": "perspective",
            "fov": a.fov,
            "fov_axis": "y",  # illum's fov is vertical
            "near_clip": 1e-3,
            "to_world": mi.ScalarTransform4f().look_at(origin=a.origin, target=a.target, up=a.up),
            "sampler": {"type": a.sampler, "sample_count": a.spp, "seed": a.seed},
            "film": {
                "type": "hdrfilm",
                "width": w,
                "height": h,
                "pixel_format": "rgb",
                "component_format": "float32",
                "rfilter": {"type": "box"},
            },
        },
    }


def cornell_scene(mi, a, tmpdir):
    parts, mtllibs = split_obj(a.obj, tmpdir)
    mats = {}
    for lib in mtllibs:
        if os.path.exists(lib):
            mats.update(parse_mtl(lib))
        else:
            print(f"mitsuba_render.py: warning: mtllib {lib} not found", file=sys.stderr)
    scene = common(mi, a)
    for n, (name, path) in enumerate(parts):
        m = mats.get(name, {"Kd": [0.8, 0.8, 0.8], "Ke": [0.0, 0.0, 0.0]})
        shape = {"type": "obj", "filename": path, "face_normals": not a.smooth_normals,
                 "bsdf": lambert(m["Kd"])}
        if max(m["Ke"]) > 0:
            shape["emitter"] = {"type": "area", "radiance": rgb(m["Ke"])}
        scene[f"part{n:03d}_{name or 'default'}"] = shape
    return scene


def armadillo_scene(mi, a):
    scene = common(mi, a)
    scene["mesh"] = {"type": "obj", "filename": a.obj, "face_normals": not a.smooth_normals,
                     "bsdf": lambert([0.8, 0.8, 0.8])}
    scene["sky"] = {"type": "constant", "radiance": rgb([1.0, 1.0, 1.0])}
    return scene


def main(argv):
    a = parse_args(argv)
    if not os.path.isfile(a.obj):
        print(f"mitsuba_render.py: {a.obj}: no such file", file=sys.stderr)
        return 2

    import drjit as dr
    import mitsuba as mi
    mi.set_variant(a.variant)
    t_import = time.perf_counter()

    tmpdir = tempfile.mkdtemp(prefix="illum-mitsuba-")
    try:
        if a.scene == "cornell":
            scene_dict = cornell_scene(mi, a, tmpdir)
        else:
            scene_dict = armadillo_scene(mi, a)
        t_prep = time.perf_counter()
        scene = mi.load_dict(scene_dict)
        t_load = time.perf_counter()
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)

    img = mi.render(scene, spp=a.spp, seed=a.seed)
    dr.eval(img)
    dr.sync_thread()
    t_render = time.perf_counter()
    mi.Bitmap(img).write(a.out)
    t_write = time.perf_counter()

    print(json.dumps({
        "renderer": f"mitsuba {mi.__version__} {a.variant}",
        "scene": a.scene,
        "res": f"{a.res[0]}x{a.res[1]}",
        "spp": a.spp,
        "max_depth": a.max_depth,
        "sampler": a.sampler,
        "import_s": round(t_import - T0, 3),
        "prepare_s": round(t_prep - t_import, 3),
        "load_s": round(t_load - t_prep, 3),
        "render_s": round(t_render - t_load, 3),
        "write_s": round(t_write - t_render, 3),
        "total_s": round(t_write - T0, 3),
        "out": a.out,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
