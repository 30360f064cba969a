#!/bin/sh
# make study-physics: issue #22.3's table (docs/simulation.md): per Box2D setting, test_sim2d's tracking error and
# the instructions per dp_arm2d_step (callgrind, noise-free). Usage: scripts/study_physics.sh BUILD_DIR
set -eu
BUILD=${1:-build}
prog="$BUILD/bench/study_physics"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| substeps | velocity it. | position it. | warm start | tip error moving (mm) | at rest (mm) | instructions per iteration |"
echo "|---|---|---|---|---|---|---|"
# substeps velocity position warm
for s in "10 8 3 1" "10 8 3 0" "10 8 2 1" "10 8 1 1" "10 8 0 1" "10 7 3 1" "10 6 3 1" "10 5 3 1" "9 8 3 1" \
         "9 8 0 1" "10 7 0 1" "10 8 0 0"; do
  # shellcheck disable=SC2086
  set -- $s
  line=$(valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" "$prog" "$@" 2>/dev/null)
  steps=$(echo "$line" | awk '{print $7}')
  ir=$(callgrind_annotate --inclusive=yes "$tmp/cg" 2>/dev/null | awk '/:dp_arm2d_step /{gsub(",","",$1); print $1; exit}')
  echo "$line" | awk -v ir="$ir" -v n="$steps" '{printf "| %s | %s | %s | %s | %s | %s | %.0f |\n", $1, $2, $3, $4, $5, $6, ir / n}'
done
