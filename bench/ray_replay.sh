#!/usr/bin/env bash
# Ray throughput of the path tracer against bare Embree on the same rays (not part of ctest).
# Usage: bash bench/ray_replay.sh [repeats]
# Renders each scene once with ILLUM_RECORD_RAYS set, replays the file with illum_ray_replay
# (needs -DILLUM_BUILD_BENCH=ON), and divides the rays recorded by the render seconds of
# unrecorded runs at the same settings (median of `repeats`). Both scenes at 16 spp: for the
# Cornell box that is a quarter of render_bench.sh's, to keep the file under 1 GB (40 bytes a
# ray). CORNELL_SPP / ARMADILLO_SPP change it.
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-5}
BIN=build/bin/illum
REPLAY=build/bin/illum_ray_replay
CORPUS=${CORPUS:-$(cd .. && pwd)/shared/corpus}
ARMADILLO=${ARMADILLO:-/tmp/armadillo-1m.obj}
CORNELL_SPP=${CORNELL_SPP:-16}
ARMADILLO_SPP=${ARMADILLO_SPP:-16}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

# replay_bench LABEL SCENE [render args...]. The unrecorded renders and the replays alternate,
# so that a change in the machine's load affects both alike (this machine is shared).
replay_bench() {
  local label=$1 scene=$2
  shift 2
  echo "== $label =="
  # (--allow-outside: the Cornell scene file is in a temporary folder and names the corpus.)
  if ! ILLUM_RECORD_RAYS="$OUT/rays.bin" "$BIN" render "$scene" "$@" -o "$OUT/x.exr" \
    --progress none --allow-outside >/dev/null 2>"$OUT/record.log"; then
    cat "$OUT/record.log" >&2
    exit 1
  fi
  : >"$OUT/seconds"
  : >"$OUT/modes"
  for _ in $(seq "$REPEATS"); do
    "$BIN" render "$scene" "$@" -o "$OUT/x.exr" --progress none --allow-outside 2>&1 |
      grep '^wrote ' |
      sed -E 's/.*render ([0-9.]+) s.*/\1/' >>"$OUT/seconds"
    "$REPLAY" "$scene" "$OUT/rays.bin" 1 >"$OUT/replay"
    grep '^mode ' "$OUT/replay" | awk '{print $2, $3}' >>"$OUT/modes"
  done
  rm -f "$OUT/rays.bin"
  grep -E '^(rays|mix)' "$OUT/replay"
  grep '^mode ' "$OUT/replay" | sed -E 's/^mode +([a-z0-9]+) .*\(([^;]*)\); (.*)/\1: \2; last run \3/'
  # Medians, and the best run of each (the least disturbed by other processes).
  local stat
  for stat in median best; do
    awk -v stat=$stat -v r="$REPEATS" '
      FILENAME ~ /seconds$/ { s[++ns] = $1; next }
      FILENAME ~ /modes$/ { v[$1, ++nm[$1]] = $2; next }
      /^rays / { n = $2 }
      function pick(a, k, lowest,   i, j, t, x) {
        for (i = 1; i <= k; ++i) x[i] = a[i]
        for (i = 1; i <= k; ++i) for (j = i + 1; j <= k; ++j)
          if (x[j] < x[i]) { t = x[i]; x[i] = x[j]; x[j] = t }
        return stat == "median" ? x[int((k + 1) / 2)] : (lowest ? x[1] : x[k])
      }
      function mode(name,   i, a) {
        for (i = 1; i <= nm[name]; ++i) a[i] = v[name, i]
        return pick(a, nm[name], 0)
      }
      END {
        sec = pick(s, ns, 1)
        # Packets: the faster of 8 and 16 lanes (16 is native only with AVX-512).
        a = mode("single"); p8 = mode("packet8"); p16 = mode("packet16"); c = mode("rayscene")
        b = p8 > p16 ? p8 : p16
        pt = n / sec * 1e-6
        best = a > b ? a : b
        printf "%s of %d: bare Embree single %.2f, packets %.2f (8: %.2f, 16: %.2f), RayScene %.2f Mrays/s; path tracer %d rays / %.3f s = %.2f Mrays/s; ratio to single %.2f, packets %.2f, best %.2f (target >= 0.70)\n",
          stat, r, a, b, p8, p16, c, n, sec, pt, pt / a, pt / b, pt / best
      }' "$OUT/seconds" "$OUT/modes" "$OUT/replay"
  done
}

if [ ! -f "$ARMADILLO" ]; then
  python3 "$CORPUS/tools/make_large_mesh.py" "$CORPUS/meshes/Armadillo.ply" "$ARMADILLO" 1
fi

cat >"$OUT/cornell.toml" <<TOML
obj = "$CORPUS/cornell/CornellBox-Original.obj"
[camera]
from = [0.0, 1.0, 3.9]
to = [0.0, 1.0, 0.0]
fov = 39.3
[render]
width = 512
height = 512
spp = 64
max_depth = 8
TOML
replay_bench "CornellBox-Original 512x512, max_depth 8, rays of $CORNELL_SPP spp" \
  "$OUT/cornell.toml" --spp "$CORNELL_SPP"
replay_bench "Armadillo 1.38 M tris 512x512, rays of $ARMADILLO_SPP spp" \
  "$ARMADILLO" --spp "$ARMADILLO_SPP" --res 512x512
