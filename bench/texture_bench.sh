#!/usr/bin/env bash
# Texture conversion on a scene's first render: the textured scene of
# tools/make_textured_scene.py (14 procedural PNGs, SIZE x SIZE each) rendered at 64x64, 1 spp,
# once with an empty .tx cache (every image converted) and once with it filled (every .tx
# reused), alternately, N times each. Prints the medians of the render's own "textures" phase
# and of the whole command, and the cache's size. Never run by ctest.
#   bash bench/texture_bench.sh [repeats (default 5)] [SIZE (default 1024)]
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-5}
SIZE=${2:-1024}
BIN=$(realpath build/bin/illum)
OUT=$(mktemp -d "${TMPDIR:-/tmp}/illum-texture-bench.XXXXXX")
trap 'rm -rf "$OUT"' EXIT
python3 tools/make_textured_scene.py "$OUT/scene" --size "$SIZE" >/dev/null

# run LABEL CACHE: one render with ILLUM_TEXTURE_CACHE=CACHE; appends "textures_s wall_s".
run() {
  local label=$1 cache=$2
  /usr/bin/time -f '%e' -o "$OUT/time" env ILLUM_TEXTURE_CACHE="$cache" "$BIN" render \
    "$OUT/scene/textured.toml" -o "$OUT/x.exr" --no-preview --res 64x64 --spp 1 \
    --progress none >"$OUT/log" 2>&1 || { cat "$OUT/log" >&2; exit 1; }
  local textures
  textures=$(grep -oE 'textures [0-9.]+ s' "$OUT/log" | awk '{print $2}')
  echo "$textures $(cat "$OUT/time")" >>"$OUT/$label"
  printf '  %-6s textures %5.2f s, whole command %5.2f s (%s)\n' "$label" "$textures" \
    "$(cat "$OUT/time")" "$(grep -oE '[0-9]+ converted, [0-9]+ from the cache' "$OUT/log")"
}

echo "== textured scene, 14 maps of ${SIZE}x${SIZE}: $REPEATS runs each, alternating"
for _ in $(seq "$REPEATS"); do
  rm -rf "$OUT/cache"
  run fresh "$OUT/cache"
  run cached "$OUT/cache"
done
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
for label in fresh cached; do
  printf '%-7s median: textures %.2f s, whole command %.2f s\n' "$label" \
    "$(cut -d' ' -f1 "$OUT/$label" | median)" "$(cut -d' ' -f2 "$OUT/$label" | median)"
done
echo "cache: $(du -sh "$OUT/cache" | cut -f1) for the 14 maps"
