#!/usr/bin/env bash
# illum lookdev against Blender's Cycles on a material preview (issue #10), whole processes,
# alternating, medians of N (default 5). Never run by ctest or CI; needs Debian's blender
# (apt-get install blender) and a Release build in build/.
#   bash bench/lookdev_peer_bench.sh [runs]
# Both at 512x512 on 2 threads, at 1 spp (the first look) and 64 spp: illum lookdev of
# lookdev_bench.sh's material on its shader ball, studio and matte ground (EXR + PNG sheet);
# Blender 3.4 with bench/peers/blender_lookdev.py (a sphere on a shadow catcher, white world,
# PNG). The scenes are alike, not identical (see the script); the figures compare the time to
# a material preview, start-up and writing included.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-5}
BIN=$PWD/build/bin/illum
PY=$PWD/bench/peers/blender_lookdev.py
command -v blender >/dev/null || { echo "no blender: apt-get install blender" >&2; exit 1; }
[ -x "$BIN" ] || { echo "no $BIN: build first" >&2; exit 1; }
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
printf 'newmtl red\nKd 0.7 0.1 0.1\nKs 0.3 0.3 0.3\nNs 200\nillum 2\n' >"$DIR/lib.mtl"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
wall() {  # wall seconds of one whole process
  local s e
  s=$(date +%s%N)
  "$@" >/dev/null 2>&1
  e=$(date +%s%N)
  echo "$(( (e - s) / 1000000 ))" | awk '{printf "%.3f\n", $1 / 1000}'
}
echo "| work (512x512, 2 threads) | illum lookdev | Blender Cycles | ratio (Blender / illum) |"
echo "|---|---|---|---|"
for spp in 1 64; do
  : >"$DIR/i"
  : >"$DIR/b"
  for _ in $(seq "$RUNS"); do
    wall "$BIN" lookdev "$DIR/lib.mtl" -o "$DIR/s.exr" --res 512x512 --spp "$spp" --threads 2 \
      -q >>"$DIR/i"
    wall blender -b --factory-startup --python "$PY" -- "$spp" "$DIR/b.png" >>"$DIR/b"
  done
  i=$(median <"$DIR/i")
  b=$(median <"$DIR/b")
  echo "| $spp spp, whole process | $i s | $b s | $(awk -v a="$b" -v c="$i" 'BEGIN {printf "%.2f", a / c}') |"
done
