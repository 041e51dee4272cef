#!/usr/bin/env bash
# Issue #7 target 4: `illum info FILE` against tinyobjloader loading the same OBJ, both as whole
# processes (start-up, dynamic linking, parse, the memory they touch, exit), alternated, with
# medians of N runs (default 9) and peak RSS. Run by hand, never in ctest or CI.
#   bash bench/info_peer_bench.sh [runs] [FILE.obj]   (default /tmp/armadillo-1m.obj, see README)
# Installs Debian's libtinyobjloader-dev when it is missing (needs root) and builds the peer,
# bench/peers/tinyobj_load.cpp, into ${ILLUM_PEERS_DIR:-~/.cache/illum-peers}.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-9}
OBJ=${2:-/tmp/armadillo-1m.obj}
BIN=build/bin/illum
PEERS_DIR=${ILLUM_PEERS_DIR:-$HOME/.cache/illum-peers}
PEER=$PEERS_DIR/tinyobj_load
[ -x "$BIN" ] || { echo "info_peer_bench.sh: build illum first (Release)" >&2; exit 1; }
[ -f "$OBJ" ] || { echo "info_peer_bench.sh: $OBJ is missing (bench/README.md)" >&2; exit 1; }
if ! [ -f /usr/include/tiny_obj_loader.h ]; then
  [ "$(id -u)" -eq 0 ] || { echo "info_peer_bench.sh: apt-get needs root" >&2; exit 1; }
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libtinyobjloader-dev >/dev/null
fi
if [ ! -x "$PEER" ] || [ bench/peers/tinyobj_load.cpp -nt "$PEER" ]; then
  mkdir -p "$PEERS_DIR"
  g++ -std=c++17 -O2 -o "$PEER" bench/peers/tinyobj_load.cpp -ltinyobjloader
fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
run() {  # run NAME CMD...: appends "wall_s rss_kib" to $TMP/NAME
  local name=$1
  shift
  /usr/bin/time -f '%e %M' -o "$TMP/t" "$@" >/dev/null 2>"$TMP/err" || { cat "$TMP/err" >&2; exit 1; }
  cat "$TMP/t" >>"$TMP/$name"
}
echo "$OBJ ($(du -m "$OBJ" | cut -f1) MB), $RUNS runs each, alternating after one warm-up each"
run warm "$BIN" info "$OBJ" --allow-outside
run warm "$PEER" "$OBJ"
for _ in $(seq "$RUNS"); do
  run illum "$BIN" info "$OBJ" --allow-outside
  run tinyobj "$PEER" "$OBJ"
done
i=$(cut -d' ' -f1 "$TMP/illum" | median) t=$(cut -d' ' -f1 "$TMP/tinyobj" | median)
ir=$(cut -d' ' -f2 "$TMP/illum" | median) tr=$(cut -d' ' -f2 "$TMP/tinyobj" | median)
awk -v i="$i" -v t="$t" -v ir="$ir" -v tr="$tr" 'BEGIN {
  printf "| work | illum info | tinyobjloader | ratio (tinyobj/illum) |\n|---|---|---|---|\n"
  printf "| whole process, wall median | %.3f s | %.3f s | %.1fx |\n", i, t, t / i
  printf "| peak RSS, median | %.0f MiB | %.0f MiB | %.1fx |\n", ir / 1024, tr / 1024, tr / ir }'
