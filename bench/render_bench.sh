#!/usr/bin/env bash
# Whole-render benchmarks (not part of ctest). Usage: bash bench/render_bench.sh [repeats]
# Needs a Release build in build/ (bash tools/setup.sh) and, for the load benchmark, the large
# Armadillo made outside the repository:
#   python3 ../shared/corpus/tools/make_large_mesh.py ../shared/corpus/meshes/Armadillo.ply \
#     /tmp/armadillo-1m.obj 1
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-5}
BIN=build/bin/illum
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

echo "== Cornell box 512x512, 64 spp, max_depth 8 (scenes/cornell-box) =="
for i in $(seq "$REPEATS"); do
  /usr/bin/time -f "%e %M" "$BIN" render scenes/cornell-box/cornell-box.toml -o "$OUT/c.exr" \
    --spp 64 --res 512x512 --max-depth 8 --progress none 2>&1 >/dev/null |
    awk '/render [0-9.]+ s/ {for (i=1;i<=NF;i++) if ($i=="render") r=$(i+1); for (i=1;i<=NF;i++) if ($i ~ /Msamples/) m=$(i-1)} END {}
         /^[0-9.]+ [0-9]+$/ {print r, m, $1, $2}'
done | tee "$OUT/runs.txt"
echo "median render seconds: $(cut -d' ' -f1 "$OUT/runs.txt" | median)"
echo "median Msamples/s:     $(cut -d' ' -f2 "$OUT/runs.txt" | median)"
echo "median wall seconds:   $(cut -d' ' -f3 "$OUT/runs.txt" | median)"
echo "peak RSS (KiB):        $(cut -d' ' -f4 "$OUT/runs.txt" | median)"

if [ -f /tmp/armadillo-1m.obj ] && [ -x build/bin/illum_bench_load ]; then
  echo "== Armadillo 1.38 M triangles: parse / mesh / BVH =="
  build/bin/illum_bench_load /tmp/armadillo-1m.obj "$REPEATS"
fi
