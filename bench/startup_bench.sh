#!/usr/bin/env bash
# Start-up benchmark (issue #7; not part of ctest). Usage: bash bench/startup_bench.sh [runs]
# For `illum --help` and a one-triangle 16x16 1 spp render (written to a temporary directory),
# over RUNS runs (default 20): the median wall time, the median and highest peak RSS, and the
# number of shared objects the dynamic loader mapped (LD_DEBUG=files), both in the process
# itself and, for comparison, in runs that load a module: a PNG preview (the display module:
# OCIO, libpng, FreeType) and a JPEG preview (OpenImageIO's imaging module).
# Wall time is taken around /usr/bin/time (which measures the RSS), so it includes one extra
# fork+exec of about a millisecond. Needs a Release build in build/ and GNU time
# (apt-get install time).
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-20}
BIN=$PWD/build/bin/illum
[ -x "$BIN" ] || { echo "no $BIN: build first" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "needs GNU time: apt-get install time" >&2; exit 1; }
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$DIR/tri.obj"
export ILLUM_TEXTURE_CACHE=$DIR/tx

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
highest() { sort -g | tail -1; }

# Shared objects loaded by one run (the executable itself excluded).
libraries() {
  (cd "$DIR" && LD_DEBUG=files "$BIN" "$@" 2>&1 >/dev/null) |
    grep -o 'file=[^ ]*' | sort -u | wc -l
}

bench() {
  local label=$1
  shift
  : >"$DIR/wall"
  : >"$DIR/rss"
  for _ in $(seq "$RUNS"); do
    local start end
    start=$(date +%s%N)
    (cd "$DIR" && /usr/bin/time -f '%M' -o "$DIR/one" "$BIN" "$@" >/dev/null 2>&1)
    end=$(date +%s%N)
    echo "$(( (end - start) / 1000 ))" >>"$DIR/wall"
    cat "$DIR/one" >>"$DIR/rss"
  done
  local wall rss top libs
  wall=$(median <"$DIR/wall")
  rss=$(median <"$DIR/rss")
  top=$(highest <"$DIR/rss")
  libs=$(libraries "$@")
  printf '%-34s wall %6.1f ms   peak RSS %6.1f MiB (max %6.1f)   %3d shared objects\n' \
    "$label" "$(echo "$wall / 1000" | bc -l)" "$(echo "$rss / 1024" | bc -l)" \
    "$(echo "$top / 1024" | bc -l)" "$libs"
}

echo "illum start-up, $RUNS runs each, medians ($(nproc) cores)"
bench "illum --help" --help
bench "render 1 triangle 16x16 1 spp" render tri.obj -o tri.exr --res 16x16 --spp 1 -q
bench "  same + --preview tri.png" render tri.obj -o tri.exr --res 16x16 --spp 1 -q \
  --preview tri.png
bench "  same + --preview tri.jpg" render tri.obj -o tri.exr --res 16x16 --spp 1 -q \
  --preview tri.jpg
