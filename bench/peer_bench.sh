#!/usr/bin/env bash
# Peer benchmark: illum against Mitsuba 3's LLVM backend (llvm_ad_rgb) on the same scenes, the
# same camera and the same sampling settings. Run by hand only: not part of ctest or CI.
#
# Usage: bash bench/peer_bench.sh [repeats]        (default 5)
# Needs: a Release build in build/ (build/bin/illum), the Mitsuba venv from
#   bash bench/peers/install_mitsuba.sh
# and, for the large-mesh item, the Armadillo made outside the repository:
#   python3 ../shared/corpus/tools/make_large_mesh.py ../shared/corpus/meshes/Armadillo.ply \
#     /tmp/armadillo-1m.obj 1
#
# For each work item the two renderers run alternately (illum, Mitsuba, illum, Mitsuba, ...),
# after one untimed warm-up run of each (page cache, Dr.Jit's kernel cache). Each run is a whole
# process timed by /usr/bin/time: wall clock (start, load, acceleration structure, render, EXR
# write) and peak RSS. (The scene files sit in a temporary folder and name the corpus, so illum
# needs --allow-outside.) Medians are reported, with ratio = Mitsuba / illum (> 1: illum is faster
# or smaller). "render" is what each renderer reports for its render phase (Mitsuba's includes
# its JIT compilation or kernel-cache lookup).
set -euo pipefail
cd "$(dirname "$0")/.."

REPEATS=${1:-5}
if ! [[ $REPEATS =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: bash bench/peer_bench.sh [repeats]" >&2
  exit 1
fi
BIN=build/bin/illum
PEERS_DIR=${ILLUM_PEERS_DIR:-$HOME/.cache/illum-peers}
MITSUBA_PY=$PEERS_DIR/mitsuba-venv/bin/python
MITSUBA_RENDER=bench/peers/mitsuba_render.py
CORNELL_OBJ=../shared/corpus/cornell/CornellBox-Original.obj
ARMADILLO_OBJ=${ARMADILLO_OBJ:-/tmp/armadillo-1m.obj}
# An explicit camera for both renderers: the Armadillo's bounds are (-63.5, -54.2, -57.7) -
# (63.5, 97.1, 57.7); this looks at the centre from +Z, closer than illum's default framing.
CORNELL_CAM=(0,1,3.5 0,1,0 40)
ARMADILLO_CAM=(0,21.4,260 0,21.4,0 40)

if [ ! -x "$BIN" ]; then
  echo "peer_bench.sh: $BIN is missing: build illum first (Release)" >&2
  exit 1
fi
if [ ! -x /usr/bin/time ]; then
  echo "peer_bench.sh: /usr/bin/time is missing: run bash bench/peers/install_mitsuba.sh" >&2
  exit 1
fi

HAVE_MITSUBA=1
if [ ! -x "$MITSUBA_PY" ]; then
  echo "peer_bench.sh: no Mitsuba venv at $PEERS_DIR/mitsuba-venv: Mitsuba is skipped" \
    "(run bash bench/peers/install_mitsuba.sh)" >&2
  HAVE_MITSUBA=0
elif [ -z "${DRJIT_LIBLLVM_PATH:-}" ]; then
  DRJIT_LIBLLVM_PATH=$(dpkg -L libllvm19 2>/dev/null |
    grep -E '/libLLVM(-19)?\.so(\.[0-9.]+)?$' | xargs -r readlink -f | sort -u | head -n1 || true)
  if [ -z "$DRJIT_LIBLLVM_PATH" ]; then
    echo "peer_bench.sh: libllvm19 is not installed: Mitsuba is skipped" \
      "(run bash bench/peers/install_mitsuba.sh)" >&2
    HAVE_MITSUBA=0
  fi
fi
export DRJIT_LIBLLVM_PATH=${DRJIT_LIBLLVM_PATH:-}

TMP=$(mktemp -d "${TMPDIR:-/tmp}/illum-peer-bench.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

median() { sort -g | awk '{a[NR] = $1} END {if (NR == 0) print "nan";
  else if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
toml_vec() { echo "[${1//,/, }]"; }

# run_one NAME TIMED CMD...: runs CMD as a whole process under /usr/bin/time; when TIMED=1
# appends "wall_s rss_kib render_s" to $TMP/NAME.runs.
run_one() {
  local name=$1 timed=$2
  shift 2
  if ! /usr/bin/time -f '%e %M' -o "$TMP/time" "$@" >"$TMP/log" 2>&1; then
    echo "peer_bench.sh: failed: $*" >&2
    cat "$TMP/log" >&2
    exit 1
  fi
  local render
  if [ "$name" = illum ]; then
    render=$(sed -nE 's/^wrote .*; render ([0-9.]+) s.*/\1/p' "$TMP/log")
  else
    render=$(sed -nE 's/.*"render_s": ([0-9.]+).*/\1/p' "$TMP/log")
  fi
  local wall rss
  read -r wall rss <"$TMP/time"
  if [ "$timed" = 1 ]; then
    echo "$wall $rss ${render:-nan}" >>"$TMP/$name.runs"
    printf '  %-8s wall %6.2f s  peak RSS %5.0f MiB  render %s s\n' "$name" "$wall" \
      "$(echo "$rss / 1024" | bc -l)" "${render:-?}"
  fi
}

ROWS=()
# bench_item LABEL ILLUM_TOML MITSUBA_ARGS...
bench_item() {
  local label=$1 toml=$2
  shift 2
  rm -f "$TMP/illum.runs" "$TMP/mitsuba.runs"
  echo "== $label ($REPEATS runs each, alternating, after one warm-up each)"
  run_one illum 0 "$BIN" render "$toml" -o "$TMP/illum.exr" --progress none --allow-outside
  if [ "$HAVE_MITSUBA" = 1 ]; then
    run_one mitsuba 0 "$MITSUBA_PY" "$MITSUBA_RENDER" "$@" --out "$TMP/mitsuba.exr"
  fi
  for _ in $(seq "$REPEATS"); do
    run_one illum 1 "$BIN" render "$toml" -o "$TMP/illum.exr" --progress none --allow-outside
    if [ "$HAVE_MITSUBA" = 1 ]; then
      run_one mitsuba 1 "$MITSUBA_PY" "$MITSUBA_RENDER" "$@" --out "$TMP/mitsuba.exr"
    fi
  done
  local col what unit i m ratio
  for col in 1 3 2; do
    case $col in
      1) what="wall (whole process)" unit=s ;;
      3) what="render (self-reported)" unit=s ;;
      2) what="peak RSS" unit=MiB ;;
    esac
    i=$(cut -d' ' -f"$col" "$TMP/illum.runs" | median)
    m=nan
    [ -f "$TMP/mitsuba.runs" ] && m=$(cut -d' ' -f"$col" "$TMP/mitsuba.runs" | median)
    if [ "$col" = 2 ]; then
      i=$(awk -v x="$i" 'BEGIN {printf "%.0f", x / 1024}')
      [ "$m" != nan ] && m=$(awk -v x="$m" 'BEGIN {printf "%.0f", x / 1024}')
    else
      i=$(awk -v x="$i" 'BEGIN {printf "%.2f", x}')
      [ "$m" != nan ] && m=$(awk -v x="$m" 'BEGIN {printf "%.2f", x}')
    fi
    if [ "$m" = nan ]; then
      m="skipped" ratio="-"
    else
      ratio=$(awk -v a="$m" -v b="$i" 'BEGIN {if (b > 0) printf "%.2f", a / b; else print "-"}')
      m="$m $unit"
    fi
    ROWS+=("| $label: $what | $i $unit | $m | $ratio |")
  done
}

echo "illum: $("$BIN" --version 2>&1 | head -n1); $(nproc) cores; medians of $REPEATS runs"
if [ "$HAVE_MITSUBA" = 1 ]; then
  echo "mitsuba: $("$MITSUBA_PY" -c 'import mitsuba as mi; print(mi.__version__)')" \
    "llvm_ad_rgb, sampler independent, DRJIT_LIBLLVM_PATH=$DRJIT_LIBLLVM_PATH"
fi

# scene_toml OBJ FROM TO FOV SPP DEPTH [EXTRA]: an illum scene file with the same camera and
# settings as the Mitsuba side, on stdout.
scene_toml() {
  printf 'obj = "%s"\n\n[camera]\nfrom = %s\nto = %s\nfov = %s\n\n' \
    "$(realpath "$1")" "$(toml_vec "$2")" "$(toml_vec "$3")" "$4"
  printf '[render]\nwidth = 512\nheight = 512\nspp = %s\nmax_depth = %s\n%s' "$5" "$6" "${7:-}"
}

if [ -f "$CORNELL_OBJ" ]; then
  scene_toml "$CORNELL_OBJ" "${CORNELL_CAM[@]}" 64 8 >"$TMP/cornell.toml"
  bench_item "Cornell 512x512 64 spp depth 8" "$TMP/cornell.toml" cornell --obj "$CORNELL_OBJ" \
    --from "${CORNELL_CAM[0]}" --to "${CORNELL_CAM[1]}" --fov "${CORNELL_CAM[2]}" \
    --res 512x512 --spp 64 --max-depth 8
  # The same with Mitsuba in Embree's robust mode, which illum always uses (Mitsuba's default is
  # the faster mode that lets about one random ray in a million through shared edges).
  bench_item "Cornell, Mitsuba with robust Embree as illum" "$TMP/cornell.toml" cornell \
    --obj "$CORNELL_OBJ" --from "${CORNELL_CAM[0]}" --to "${CORNELL_CAM[1]}" \
    --fov "${CORNELL_CAM[2]}" --res 512x512 --spp 64 --max-depth 8 --robust
else
  echo "== Cornell skipped: $CORNELL_OBJ is missing (the shared corpus sits beside the repo)" >&2
fi

if [ -f "$ARMADILLO_OBJ" ]; then
  scene_toml "$ARMADILLO_OBJ" "${ARMADILLO_CAM[@]}" 16 16 \
    $'\n[environment]\ncolor = [1.0, 1.0, 1.0]\n' >"$TMP/armadillo.toml"
  bench_item "Armadillo 1.38M tris 512x512 16 spp" "$TMP/armadillo.toml" armadillo \
    --obj "$ARMADILLO_OBJ" --from "${ARMADILLO_CAM[0]}" --to "${ARMADILLO_CAM[1]}" \
    --fov "${ARMADILLO_CAM[2]}" --res 512x512 --spp 16 --max-depth 16
else
  echo "== Armadillo skipped: $ARMADILLO_OBJ is missing; make it with" >&2
  echo "   python3 ../shared/corpus/tools/make_large_mesh.py" \
    "../shared/corpus/meshes/Armadillo.ply $ARMADILLO_OBJ 1" >&2
fi

if [ ${#ROWS[@]} -gt 0 ]; then
  echo
  echo "| work | illum | Mitsuba llvm | ratio (mitsuba/illum) |"
  echo "|---|---|---|---|"
  printf '%s\n' "${ROWS[@]}"
fi
