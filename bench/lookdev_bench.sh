#!/usr/bin/env bash
# Fast first look of illum lookdev (issue #10): time to the first pass and to 64 spp of a 512x512
# render of an untextured material, and the re-render latency after saving the MTL under
# --watch (from the save to the first pass of the new render written), and the same after saving
# a 1024x1024 texture the material maps. Never run by ctest.
#   bash bench/lookdev_bench.sh [build/bin/illum]
set -euo pipefail
ILLUM=$(realpath "${1:-build/bin/illum}")
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
cd "$DIR"
printf 'newmtl red\nKd 0.7 0.1 0.1\nKs 0.3 0.3 0.3\nNs 200\nillum 2\n' > lib.mtl
python3 - "$ILLUM" <<'PY'
import os, re, subprocess, sys, time
illum = sys.argv[1]
def wait(log, pattern, n, t0, timeout=60):
    while time.time() - t0 < timeout:
        text = open(log).read()
        if len(re.findall(pattern, text)) >= n:
            return time.time()
        time.sleep(0.005)
    raise SystemExit("timed out waiting for " + pattern)
log = open("log.txt", "w")
t0 = time.time()
p = subprocess.Popen([illum, "lookdev", "lib.mtl", "--watch", "-o", "w.exr", "--res", "512x512",
                      "--spp", "64"], stderr=log)
t1 = wait("log.txt", r"pass 1 \(", 1, t0)
t2 = wait("log.txt", r"wrote w.exr", 1, t0)
first = re.search(r"pass 1 \(1 spp\) after [0-9.]+ s \(([0-9.]+) s since start\)", open("log.txt").read())
print(f"first pass (1 spp, 512x512): {float(first.group(1)):.3f} s after start ({t1 - t0:.3f} s wall incl. exec)")
print(f"64 spp complete: {t2 - t0:.3f} s wall")
latencies = []
for i in range(5):
    time.sleep(0.3)
    with open("lib.mtl.tmp", "w") as f:
        f.write(f"newmtl red\nKd 0.7 0.{i+2} 0.1\nKs 0.3 0.3 0.3\nNs 200\nillum 2\n")
    ts = time.time()
    os.rename("lib.mtl.tmp", "lib.mtl")
    te = wait("log.txt", r"pass 1 \(", i + 2, ts)
    latencies.append(te - ts)
    wait("log.txt", r"wrote w.exr", i + 2, ts)
p.terminate(); p.wait()
print("save -> first pass of the new render: " + ", ".join(f"{l:.3f}" for l in latencies) + " s")

# A texture save: map_Kd of a 1024x1024 PNG, replaced five times by another picture (gradients
# of other colours under grain, about as compressible as a photograph: new content, so each save
# converts a new .tx, in a cache of its own).
import random, struct, zlib
def picture_png(path, n, a, b, seed):
    r = random.Random(seed)
    rows = []
    for y in range(n):
        t = y / (n - 1)
        base = bytes(min(255, int(a[c] * (1 - t) + b[c] * t)) for c in range(3)) * n
        grain = r.randbytes(3 * n)
        rows.append(b"\0" + bytes(min(255, p + (g >> 3)) for p, g in zip(base, grain)))
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", n, n, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(b"".join(rows), 6)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)
picture_png("tex.png", 1024, (200, 40, 40), (230, 230, 230), 0)
for i in range(5):
    picture_png(f"tex{i}.png", 1024, (40, 40 + 40 * i, 200), (230, 200 - 30 * i, 90), i + 1)
with open("tex.mtl", "w") as f:
    f.write("newmtl tex\nKd 1 1 1\nmap_Kd tex.png\nillum 1\n")
env = dict(os.environ, ILLUM_TEXTURE_CACHE=os.path.abspath("txcache"))
log = open("tlog.txt", "w")
t0 = time.time()
p = subprocess.Popen([illum, "lookdev", "tex.mtl", "--watch", "-o", "t.exr", "--res", "512x512",
                      "--spp", "8"], stderr=log, env=env)
wait("tlog.txt", r"wrote t.exr", 1, t0)
latencies = []
for i in range(5):
    time.sleep(0.3)
    os.replace(f"tex{i}.png", "tex.png")
    ts = time.time()
    te = wait("tlog.txt", r"pass 1 \(", i + 2, ts)
    latencies.append(te - ts)
    wait("tlog.txt", r"wrote t.exr", i + 2, ts)
p.terminate(); p.wait()
print("texture save (1024x1024 PNG) -> first pass: " + ", ".join(f"{l:.3f}" for l in latencies) + " s")
PY
