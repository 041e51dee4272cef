#!/usr/bin/env python3
"""Soak test (issue #11; not part of CI): renders many mutated scenes with the real illum
binary and reports every run that crashed (a signal), hung (timeout) or exited with a code
other than the documented 0 (success), 1 (usage), 2 (load error) and 4 (write error); 3, a
render failure, counts as a finding too.

Each case copies one seed scene (a small folder of scenes/, OBJ + MTL + scene file, with its
textures) into a private folder, mutates its text files (byte flips, deleted, duplicated and
swapped lines, OBJ/MTL keywords and extreme numbers spliced in; sometimes a texture truncated),
and runs `illum render` at a tiny resolution with 1 spp, or now and then `illum info`.
Findings are kept in OUT/findings/<n>/ with the command; a summary goes to stdout and
OUT/summary.json (SIGTERM or Ctrl-C stops early, with the summary of the runs so far).

  python3 tools/soak.py --illum build/bin/illum --runs 10000 --out /tmp/illum-soak [--seed N]
"""
import argparse
import json
import os
import pathlib
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCUMENTED = {0, 1, 2, 4}
MAX_SEED_BYTES = 64 * 1024  # per text file; bigger scenes are not used as seeds
KEYWORDS = ("v vt vn vp f l p g o s mg usemtl mtllib call csh curv surf cstype deg end newmtl Ka "
            "Kd Ks Ke Tf Tr illum d Ns Ni sharpness map_Ka map_Kd map_Ks map_Ke map_d map_Ns bump "
            "map_Bump disp decal refl norm Pr Pm Ps Pc Pcr aniso anisor map_Pr map_Pm map_RMA "
            "-s -o -t -mm -bm -clamp -blendu -blendv -texres -imfchan -type -colorspace -halo "
            "spectral xyz").split()
NUMBERS = ["0", "-0", "1", "-1", "2", "3", "10", "1e18", "-1e18", "1e30", "3.4e38", "1e39", "nan",
           "inf", "-inf", "1e-45", "2147483648", "-2147483649", "4294967296", "99999999999",
           "0x10", "1.", ".5", "+", "-", "1e", "16777217", "65536"]
TOML_LINES = ["fov = 179.9", "fov = 0.0001", "from = [1e30, 0.0, 0.0]", "to = [0.0, 0.0, 0.0]",
              "up = [0.0, 0.0, 0.0]", "type = \"orthographic\"", "height = 1e-30",
              "max_depth = 100000", "spp = 0", "width = 0", "[[light]]", "type = \"sphere\"",
              "radius = 1e20", "intensity = 1e38", "[environment]", "color = [1.0, 1.0, 1.0]",
              "map = \"missing.exr\"", "rotation = 1e30", "policy = \"classic\"",
              "policy = \"blender\"", "sampler = \"independent\""]


def seed_scenes():
    seeds = []
    for scene in sorted((ROOT / "scenes").iterdir()):
        texts = [f for f in scene.iterdir() if f.suffix in (".obj", ".mtl", ".toml")]
        if texts and all(f.stat().st_size <= MAX_SEED_BYTES for f in texts):
            seeds.append(scene)
    return seeds


def mutate_text(rng, data, kind):
    lines = data.split(b"\n")
    for _ in range(rng.randint(1, 6)):
        op = rng.randrange(8)
        i = rng.randrange(len(lines)) if lines else 0
        if op == 0 and data:  # byte flips
            line = bytearray(lines[i]) if lines else bytearray()
            for _ in range(rng.randint(1, 4)):
                if line:
                    line[rng.randrange(len(line))] = rng.randrange(256)
            if lines:
                lines[i] = bytes(line)
        elif op == 1 and lines:
            del lines[i]
        elif op == 2 and lines:
            lines.insert(i, lines[rng.randrange(len(lines))])
        elif op == 3 and len(lines) > 1:
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == 4 and lines:  # a number replaced by an extreme one
            words = lines[i].split(b" ")
            k = rng.randrange(len(words))
            words[k] = rng.choice(NUMBERS).encode()
            lines[i] = b" ".join(words)
        elif op == 5:  # a keyword statement with random arguments
            args = " ".join(rng.choice(NUMBERS + KEYWORDS + ["a.png", "x.obj", "m.mtl", "c.rfl"])
                            for _ in range(rng.randint(0, 5)))
            lines.insert(i, (rng.choice(KEYWORDS) + " " + args).encode())
        elif op == 6 and kind == ".toml":
            lines.insert(i, rng.choice(TOML_LINES).encode())
        elif op == 7 and lines:  # a long line
            lines[i] = lines[i] * rng.randint(2, 200)
    out = b"\n".join(lines)
    if rng.random() < 0.05:
        out = out[: rng.randrange(len(out) + 1)]
    return out


def make_case(rng, seed, work):
    folder = work / "scene"
    shutil.rmtree(folder, ignore_errors=True)
    shutil.copytree(seed, folder)
    # The OBJ and MTL files always, the scene file a quarter of the time (a broken scene file
    # stops the load at once, exit 2, and reaches nothing else).
    for f in folder.iterdir():
        if f.suffix in (".obj", ".mtl") or (f.suffix == ".toml" and rng.random() < 0.25):
            f.write_bytes(mutate_text(rng, f.read_bytes(), f.suffix))
    images = [f for f in folder.rglob("*") if f.suffix in (".png", ".jpg", ".exr")]
    if images and rng.random() < 0.1:
        img = rng.choice(images)
        data = img.read_bytes()
        img.write_bytes(data[: rng.randrange(len(data) + 1)])
    tomls = [f for f in folder.iterdir() if f.suffix == ".toml"]
    objs = [f for f in folder.iterdir() if f.suffix == ".obj"]
    entry = rng.choice(tomls) if tomls and rng.random() < 0.7 else rng.choice(objs or tomls)
    return folder, entry


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--illum", default=str(ROOT / "build/bin/illum"))
    ap.add_argument("--runs", type=int, default=10000)
    ap.add_argument("--out", default=None)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--report-every", type=int, default=100, help="progress line every N runs")
    args = ap.parse_args()
    out = pathlib.Path(args.out or tempfile.mkdtemp(prefix="illum-soak-"))
    out.mkdir(parents=True, exist_ok=True)
    rng = random.Random(args.seed)
    seeds = seed_scenes()
    if not seeds:
        sys.exit("soak: no seed scenes")
    work = pathlib.Path(tempfile.mkdtemp(prefix=f"illum-soak-work-{os.getpid()}-"))
    env = dict(os.environ, ILLUM_TEXTURE_CACHE=str(work / "tx"))
    codes, findings, start = {}, [], time.time()
    done = 0
    # SIGTERM (or Ctrl-C) ends the soak early with the summary of the runs done so far.
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    try:
        for n in range(args.runs):
            seed = rng.choice(seeds)
            folder, entry = make_case(rng, seed, work)
            if rng.random() < 0.1:
                cmd = [args.illum, "info", entry.name]
            else:
                cmd = [args.illum, "render", entry.name, "-o", str(work / "out.exr"), "--res",
                       rng.choice(["8x8", "4x3", "16x16", "1x1"]), "--spp", "1", "--max-depth",
                       "4", "--threads", "1", "--progress", "none", "--no-preview"]
            t0 = time.time()
            try:
                r = subprocess.run(cmd, cwd=folder, env=env, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, timeout=args.timeout)
                code, why = r.returncode, None
                if code < 0:
                    why = f"signal {-code}"
                elif code not in DOCUMENTED:
                    why = f"exit code {code}"
                stderr = r.stderr
            except subprocess.TimeoutExpired as e:
                code, why, stderr = "timeout", f"timeout after {args.timeout:.0f} s", e.stderr or b""
            codes[str(code)] = codes.get(str(code), 0) + 1
            if why:
                keep = out / "findings" / str(len(findings))
                shutil.copytree(folder, keep)
                (keep / "command.txt").write_text(" ".join(cmd) + f"\n{why}\n")
                (keep / "stderr.txt").write_bytes(stderr[-20000:])
                findings.append({"case": n, "seed": seed.name, "why": why, "dir": str(keep),
                                 "seconds": round(time.time() - t0, 2)})
                print(f"soak: case {n} ({seed.name}): {why}; kept in {keep}", flush=True)
            done = n + 1
            if (n + 1) % args.report_every == 0:
                print(f"soak: {n + 1} runs, {len(findings)} findings, {time.time() - start:.0f} s,"
                      f" exit codes {codes}", flush=True)
    except KeyboardInterrupt:
        print(f"soak: stopped after {done} runs", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    summary = {"runs": done, "requested": args.runs, "seconds": round(time.time() - start, 1), "exitCodes": codes,
               "findings": findings, "seedScenes": [s.name for s in seeds], "seed": args.seed}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary, indent=2))
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
