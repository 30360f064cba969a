#!/bin/sh
# Sweeps that scale (issue #22.4): a 10^5-point sampled sweep folder with synthetic summary.csv files (20 rows each,
# the default protocol's 2 conditions x 10 runs), gathered under /usr/bin/time -v; then what a point costs beyond its
# runs (paint_sim with --iterations 1 against a default-size point). Prints BENCH lines. Usage: sweep_scale.sh BIN_DIR [POINTS]
set -eu
bin=$1
n=${2:-100000}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dp_sweep_scale.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/spec.yaml" <<SPEC
sample: {method: lhs, points: $n, seed: 1}
ranges:
  cerebellum.k_noi: [0.1, 1.0]
  cerebellum.eta: [0.001, 0.01, log]
SPEC
# One real summary.csv (the default protocol, 1 iteration: the columns are what matters), copied to every point.
"$bin/paint_sim" --quiet --no-render --trace none --iterations 30 --out "$tmp/one" >/dev/null
/usr/bin/python3 - "$tmp" "$n" <<'PY'
import os, sys
tmp, n = sys.argv[1], int(sys.argv[2])
text = open(os.path.join(tmp, "one", "summary.csv")).read()
width = max(4, len(str(n - 1)))
for p in range(n):
    d = os.path.join(tmp, "points", str(p).zfill(width))
    os.makedirs(d)
    with open(os.path.join(d, "summary.csv"), "w") as f:
        f.write(text)
PY
rows=$(($(wc -l <"$tmp/one/summary.csv") - 1))
/usr/bin/time -v "$bin/paint_sweep" --spec "$tmp/spec.yaml" --out "$tmp" --gather --quiet 2>"$tmp/time.txt"
wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$tmp/time.txt" | awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }')
rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$tmp/time.txt")
lines=$(wc -l <"$tmp/sweep.csv")
[ "$lines" -eq $((n * rows + 1)) ] || { echo "sweep_scale: sweep.csv has $lines lines, not $((n * rows + 1))" >&2; exit 1; }
echo "BENCH sweep_gather_${n}_points_wall_s $wall s (target <= 60; $rows rows a point, $(du -m "$tmp/sweep.csv" | cut -f1) MB of sweep.csv)"
echo "BENCH sweep_gather_${n}_points_peak_rss_mib $(awk "BEGIN{printf \"%.1f\", $rss/1024}") MiB (target <= 1024)"

# Cost per point beyond its runs: a point's command (as jobs.txt runs it) at 1 iteration against the default size,
# user+system CPU seconds (less noisy than wall clock on a shared machine), median of 3.
cfg="$tmp/point.yaml"
"$bin/paint_sim" --help >/dev/null 2>&1 || true
printf 'experiment: {seed: 1}\n' >"$cfg"
cpu() { # extra options; the median CPU seconds of 3 runs
    for i in 1 2 3; do
        rm -rf "$tmp/pt"
        /usr/bin/time -f "%U %S" -o "$tmp/cpu.txt" "$bin/paint_sim" --config "$cfg" --out "$tmp/pt" --no-render --quiet \
            --jobs 1 --trace none "$@"
        awk '{ printf "%.3f\n", $1 + $2 }' "$tmp/cpu.txt"
    done | sort -n | sed -n 2p
}
small=$(cpu --iterations 1)
full=$(cpu)
echo "BENCH sweep_point_overhead_cpu_s $small s (one point at 1 iteration: process start, libraries, config, run set-up)"
echo "BENCH sweep_point_overhead_frac $(awk "BEGIN{printf \"%.4f\", $small/$full}") of a default point's $full s (target <= 0.05)"
