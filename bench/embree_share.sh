#!/usr/bin/env bash
# Where the Cornell render's CPU time goes, in illum and in Mitsuba 3 (llvm_ad_rgb), which both
# trace with Embree 3: each whole process is sampled by `perf record` (cpu-clock, 999 Hz on
# every thread) and its samples are split into Embree's library and the rest. Run by hand only:
# not part of ctest or CI.
#
# Usage: bash bench/embree_share.sh [rounds]        (default 3; the renderers alternate)
# Needs: perf (Debian's linux-perf, with kernel.perf_event_paranoid <= 1 or root), a Release
# build in build/, and the Mitsuba venv of bash bench/peers/install_mitsuba.sh.
#
# Why: issue #7 asks for a Cornell render 1.5 times faster than Mitsuba's. Both spend most of
# their time inside the same ray-tracing library, so the CPU seconds a renderer spends in Embree
# bound what any shading speed-up can reach: with E seconds in Embree, a render takes at least E.
# The last column divides Mitsuba's whole CPU time by illum's Embree seconds: the ratio illum
# would reach if its own code took no time at all.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}
if ! [[ $ROUNDS =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: bash bench/embree_share.sh [rounds]" >&2
  exit 1
fi
BIN=build/bin/illum
PEERS_DIR=${ILLUM_PEERS_DIR:-$HOME/.cache/illum-peers}
MITSUBA_PY=$PEERS_DIR/mitsuba-venv/bin/python
CORNELL_OBJ=$(realpath ../shared/corpus/cornell/CornellBox-Original.obj)
for need in "$BIN" "$MITSUBA_PY"; do
  [ -x "$need" ] || { echo "embree_share.sh: $need is missing (see the header)" >&2; exit 1; }
done
command -v perf >/dev/null || { echo "embree_share.sh: perf is missing (apt-get install linux-perf)" >&2; exit 1; }
if [ -z "${DRJIT_LIBLLVM_PATH:-}" ]; then
  DRJIT_LIBLLVM_PATH=$(dpkg -L libllvm19 2>/dev/null |
    grep -E '/libLLVM(-19)?\.so(\.[0-9.]+)?$' | xargs -r readlink -f | sort -u | head -n1 || true)
fi
export DRJIT_LIBLLVM_PATH

TMP=$(mktemp -d "${TMPDIR:-/tmp}/illum-embree-share.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
# The camera and settings of peer_bench.sh's Cornell item.
printf 'obj = "%s"\n\n[camera]\nfrom = [0.0, 1.0, 3.5]\nto = [0.0, 1.0, 0.0]\nfov = 40\n\n' \
  "$CORNELL_OBJ" >"$TMP/cornell.toml"
printf '[render]\nwidth = 512\nheight = 512\nspp = 64\nmax_depth = 8\n' >>"$TMP/cornell.toml"

# profile NAME CMD...: appends "total_samples embree_samples wall_s" to $TMP/NAME.runs.
profile() {
  local name=$1
  shift
  local start end
  start=$(date +%s.%N)
  if ! perf record -q -F 999 -o "$TMP/perf.data" "$@" >"$TMP/log" 2>&1; then
    echo "embree_share.sh: failed: $*" >&2
    cat "$TMP/log" >&2
    exit 1
  fi
  end=$(date +%s.%N)
  perf report -i "$TMP/perf.data" --stdio --sort dso -F sample,dso -g none 2>/dev/null |
    awk -v wall="$(echo "$end - $start" | bc -l)" '
      /^#/ || NF < 2 { next }
      { total += $1; if ($2 ~ /libembree/) embree += $1 }
      END { printf "%d %d %.3f\n", total, embree, wall }' >>"$TMP/$name.runs"
  tail -n1 "$TMP/$name.runs" | awk -v n="$name" \
    '{printf "  %-8s %6.2f CPU s, Embree %5.2f s (%4.1f%%), wall %5.2f s\n", n, $1 / 999, $2 / 999, 100 * $2 / $1, $3}'
}

echo "== CornellBox-Original 512x512 64 spp depth 8: $ROUNDS rounds, alternating"
for _ in $(seq "$ROUNDS"); do
  profile illum "$BIN" render "$TMP/cornell.toml" -o "$TMP/illum.exr" --progress none --allow-outside
  profile mitsuba "$MITSUBA_PY" bench/peers/mitsuba_render.py cornell --obj "$CORNELL_OBJ" \
    --from 0,1,3.5 --to 0,1,0 --fov 40 --res 512x512 --spp 64 --max-depth 8 --out "$TMP/m.exr"
done

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
col() { awk -v c="$2" '{print $c}' "$TMP/$1.runs" | median; }
it=$(col illum 1) ie=$(col illum 2) iw=$(col illum 3)
mt=$(col mitsuba 1) me=$(col mitsuba 2) mw=$(col mitsuba 3)
echo
echo "| medians of $ROUNDS | CPU s | in Embree | outside Embree | wall s |"
echo "|---|---|---|---|---|"
awk -v t="$it" -v e="$ie" -v w="$iw" 'BEGIN {printf "| illum | %.2f | %.2f s (%.1f%%) | %.2f s | %.2f |\n", t / 999, e / 999, 100 * e / t, (t - e) / 999, w}'
awk -v t="$mt" -v e="$me" -v w="$mw" 'BEGIN {printf "| Mitsuba 3 llvm_ad_rgb | %.2f | %.2f s (%.1f%%) | %.2f s | %.2f |\n", t / 999, e / 999, 100 * e / t, (t - e) / 999, w}'
awk -v it="$it" -v ie="$ie" -v mt="$mt" 'BEGIN {
  printf "\nMitsuba CPU / illum CPU: %.2fx now; with illum'"'"'s own code free: at most %.2fx (issue #7 asks 1.5x)\n", mt / it, mt / ie }'
