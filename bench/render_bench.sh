#!/usr/bin/env bash
# Whole-render benchmarks (not part of ctest). Usage: bash bench/render_bench.sh [repeats]
# Needs a Release build in build/ (bash tools/setup.sh; for the load benchmark configure with
# -DILLUM_BUILD_BENCH=ON) and, for the large-mesh figures, the Armadillo made outside the
# repository:
#   python3 ../shared/corpus/tools/make_large_mesh.py ../shared/corpus/meshes/Armadillo.ply \
#     /tmp/armadillo-1m.obj 1
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-5}
BIN=build/bin/illum
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

# Runs one render REPEATS times; prints the median render seconds, Msamples/s, wall seconds and
# peak RSS (MiB, /usr/bin/time -f %M); the peak's median is left in $PEAK_MIB.
bench_render() {
  local label=$1
  shift
  : >"$OUT/runs"
  for _ in $(seq "$REPEATS"); do
    local start end line
    start=$(date +%s.%N)
    line=$(/usr/bin/time -f 'peakKB %M' "$BIN" render "$@" -o "$OUT/x.exr" --progress none 2>&1 |
      grep -E '^wrote |^peakKB ' | tr '\n' ' ')
    end=$(date +%s.%N)
    echo "$line" | sed -E 's/.*render ([0-9.]+) s, ([0-9.]+) Msamples.*peakKB ([0-9]+).*/\1 \2 \3/' |
      awk -v w="$(echo "$end - $start" | bc)" '{print $1, $2, w, $3 / 1024}' >>"$OUT/runs"
  done
  PEAK_MIB=$(cut -d' ' -f4 "$OUT/runs" | median)
  printf '%-58s render %6.2f s  %6.2f Msamples/s  wall %6.2f s  peak RSS %4.0f MiB\n' "$label" \
    "$(cut -d' ' -f1 "$OUT/runs" | median)" "$(cut -d' ' -f2 "$OUT/runs" | median)" \
    "$(cut -d' ' -f3 "$OUT/runs" | median)" "$PEAK_MIB"
}

[ "${SKIP_CORNELL:-}" ] || bench_render "Cornell box 512x512, 64 spp, max_depth 8" \
  scenes/cornell-box/cornell-box.toml --spp 64 --res 512x512 --max-depth 8
if [ -f /tmp/armadillo-1m.obj ]; then
  # The process's own baseline: the same render of one triangle.
  printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$OUT/one.obj"
  bench_render "one triangle 512x512, 16 spp (memory baseline)" "$OUT/one.obj" --spp 16 \
    --res 512x512
  BASE_MIB=$PEAK_MIB
  bench_render "Armadillo 1.38 M tris 512x512, 16 spp, white sky, Kd 0.8" \
    /tmp/armadillo-1m.obj --spp 16 --res 512x512
  awk -v p="$PEAK_MIB" -v b="$BASE_MIB" 'BEGIN {
    printf "Armadillo memory above the baseline: %.0f MiB, %.0f bytes per triangle\n",
      p - b, (p - b) * 1048576 / 1383776 }'
  if [ -x build/bin/illum_bench_load ]; then
    echo "== Armadillo 1.38 M triangles: parse / mesh / BVH (median of $REPEATS) =="
    build/bin/illum_bench_load /tmp/armadillo-1m.obj "$REPEATS"
  fi
fi
