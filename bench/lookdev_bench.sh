#!/usr/bin/env bash
# Fast first look of illum lookdev (issue #10): time to the first pass and to 64 spp of a 512x512
# render of an untextured material, and the re-render latency after saving the MTL under
# --watch (from the save to the first pass of the new render written). Never run by ctest.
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
PY
