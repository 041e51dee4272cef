#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz one after another, each for SECONDS, on its seed
# corpus (BUILD/fuzz/corpus, tools/fuzz-corpus.py) plus the regression inputs in
# tests/fuzz/regressions/<target>, with the dictionary tests/fuzz/illum.dict.
#
#   bash tools/fuzz.sh BUILD SECONDS [TARGET...]     (targets: obj mtl texture_options rfl
#                                                     scene_file scene_folder; default all)
#
# BUILD is a build directory configured with -DILLUM_BUILD_FUZZ=ON (tools/sanitize.sh makes
# one) whose `fuzz` target is built. New coverage goes to BUILD/fuzz/work/<target>, findings to
# BUILD/fuzz/findings/<target>/ (crash-*, timeout-*, oom-*), the output to
# BUILD/fuzz/logs/<target>.log. One line per target: wall and CPU seconds (the fuzzer and its
# fork-mode children), runs, cov, ft and findings.
# ILLUM_FUZZ_KEEP_GOING=1: fork mode (-fork=1), which goes on after a finding (offline runs).
# Exit status 1 when any target found anything.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ $# -lt 2 ]; then
  sed -n '2,15p' "$0" >&2
  exit 2
fi
build="$(cd "$1" && pwd)"
seconds="$2"
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(obj mtl texture_options rfl scene_file scene_folder)

status=0
for t in "${targets[@]}"; do
  bin="$build/fuzz/fuzz_$t"
  if [ ! -x "$bin" ]; then
    echo "fuzz: $bin is missing (build the 'fuzz' target of $build)" >&2
    status=1
    continue
  fi
  work="$build/fuzz/work/$t"
  findings="$build/fuzz/findings/$t"
  log="$build/fuzz/logs/$t.log"
  mkdir -p "$work" "$findings" "$(dirname "$log")"
  seeds=("$build/fuzz/corpus/$t")
  [ -d "$root/tests/fuzz/regressions/$t" ] && seeds+=("$root/tests/fuzz/regressions/$t")
  mode=()
  [ "${ILLUM_FUZZ_KEEP_GOING:-0}" = 1 ] &&
    mode=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  before=$(find "$findings" -type f | wc -l)
  start=$(date +%s)
  # -timeout: an input that takes 10 s is a hang; -rss_limit_mb: a 2 GB input is a blow-up.
  /usr/bin/time -f "%U %S" -o "$log.cpu" \
    "$bin" "${mode[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=16384 -print_final_stats=1 -dict="$root/tests/fuzz/illum.dict" \
    -artifact_prefix="$findings/" "$work" "${seeds[@]}" >"$log" 2>&1
  rc=$?
  cpu=$(tail -1 "$log.cpu" | awk '{ printf "%d", $1 + $2 }')
  elapsed=$(( $(date +%s) - start ))
  after=$(find "$findings" -type f | wc -l)
  runs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1)
  if [ -z "$runs" ]; then  # fork mode prints no final stats: the last progress line's count
    runs=$(grep -Eo '^#[0-9]+' "$log" | tail -1 | tr -d '#')
  fi
  cov=$(grep -Eo 'cov: [0-9]+' "$log" | tail -1 | grep -Eo '[0-9]+')
  ft=$(grep -Eo 'ft: [0-9]+' "$log" | tail -1 | grep -Eo '[0-9]+')
  found=$((after - before))
  echo "fuzz $t: ${elapsed}s (cpu ${cpu:-?}s), ${runs:-?} runs, cov ${cov:-?}, ft ${ft:-?}, findings $found (exit $rc; log $log)"
  if [ "$found" -gt 0 ] || { [ "$rc" -ne 0 ] && [ "${ILLUM_FUZZ_KEEP_GOING:-0}" != 1 ]; }; then
    status=1
    grep -E 'ERROR|SUMMARY|property failed|Test unit written' "$log" | head -20 >&2
  fi
done
exit $status
