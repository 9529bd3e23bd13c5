#!/bin/bash
# Runs a list of steps on the device machine within one budget and packs what they printed.
#
# usage (on the device, from the repository root, the bundle unpacked in .gpu/):
#   STEPS=FILE .gpu/device_job.sh BUDGET_SECONDS
# FILE (in .gpu/) has one step a line, "NAME SECONDS COMMAND" ('#' lines skipped); $R is the
# folder a command may write files to. Each step's output goes to $R/NAME.txt, its exit status
# and duration to $R/log.txt; a step gets at most SECONDS, and at most what is left of the
# budget. $OUT/r.tar.xz is rewritten after every step, so a killed job still returns the
# steps that ran. Why a tarball: the device returns a limited number of files.
# Preparing it here: scripts/device_bundle.sh STEPS_FILE.
BUDGET=${1:-400}
HERE=$(cd "$(dirname "$0")" && pwd)
R=/tmp/r
mkdir -p "$R"
export R
pack() {
  nvidia-smi > "$R/gpu.txt" 2>&1
  tar cJf "$OUT/r.tar.xz" -C /tmp r
}
trap pack EXIT
trap 'exit 143' TERM INT
START=$(date +%s)
nvidia-smi --query-gpu=name,clocks.sm,clocks.max.sm,power.draw --format=csv > "$R/gpu0.txt" 2>&1
while read -r NAME SECS CMD; do
  [ -z "$NAME" ] && continue
  case "$NAME" in \#*) continue ;; esac
  NOW=$(date +%s)
  LEFT=$((BUDGET - (NOW - START)))
  if [ "$LEFT" -lt 5 ]; then
    echo "$NAME skipped (budget)" >> "$R/log.txt"
    continue
  fi
  [ "$SECS" -gt "$LEFT" ] && SECS=$LEFT
  T0=$(date +%s.%N)
  timeout "$SECS" bash -c "$CMD" > "$R/$NAME.txt" 2>&1
  RC=$?
  T1=$(date +%s.%N)
  echo "$NAME rc=$RC $(awk -v a="$T0" -v b="$T1" 'BEGIN { printf "%.1f", b - a }') s" >> "$R/log.txt"
  tar cJf "$OUT/r.tar.xz" -C /tmp r
done < "$HERE/$STEPS"
