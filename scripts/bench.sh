#!/bin/sh
# Runs every bench program given as an argument (each prints `BENCH <name> <value> <unit>` lines),
# then counts host instructions per step of the core functions with callgrind.
set -eu
for b in "$@"; do
  "$b"
done

# Instructions of one call, counted inside the function only (--toggle-collect), N calls divided.
# callgrind's profile goes to a temporary of ours, never to a device (docs/reliability.md, "Output files").
count_per_call() { # program function steps
  cg=$(mktemp)
  out=$(valgrind --tool=callgrind --callgrind-out-file="$cg" --toggle-collect="$2" "$1" --steps "$3" 2>&1 >/dev/null)
  rm -f "$cg"
  total=$(printf '%s\n' "$out" | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
  echo $((total / $3))
}
BUILD=${BUILD:-build}
if command -v valgrind >/dev/null 2>&1 && [ -x "$BUILD/bench/bench_cereb" ]; then
  n=20000
  per=$(count_per_call "$BUILD/bench/bench_cereb" dp_cereb_step $n)
  echo "BENCH cereb_step_instructions $per instr/step"
  echo "BENCH cereb_step_instructions_per_basis $(awk "BEGIN{printf \"%.1f\", $per/50}") instr/basis (target <= 45)"
fi
if command -v valgrind >/dev/null 2>&1 && [ -x "$BUILD/bench/bench_reactive" ]; then
  # dp_ctrl_step calls the reactive layer through dp_reactive_step_dir and the contextual layer through
  # dp_context_step_seen (issue #23): the functions counted here (their plain forms are not called).
  echo "BENCH reactive_step_instructions $(count_per_call "$BUILD/bench/bench_reactive" dp_reactive_step_dir 20000) instr/step"
  echo "BENCH ctrl_step_instructions $(count_per_call "$BUILD/bench/bench_reactive" dp_ctrl_step 20000) instr/step"
fi
if command -v valgrind >/dev/null 2>&1 && [ -x "$BUILD/bench/bench_context" ]; then
  echo "BENCH context_step_instructions $(count_per_call "$BUILD/bench/bench_context" dp_context_step_seen 20000) instr/step"
  echo "BENCH ctrl_step_with_context_instructions $(count_per_call "$BUILD/bench/bench_context" dp_ctrl_step 20000) instr/step"
fi

# The default protocol end to end (10 + 10 runs of 3000 iterations), as a user runs it.
if [ -x "$BUILD/bin/paint_sim" ]; then
  tmp=$(mktemp -d)
  for mode in no-render render; do
    flag=""; [ "$mode" = no-render ] && flag="--no-render"
    t0=$(date +%s.%N)
    "$BUILD/bin/paint_sim" --quiet $flag --out "$tmp/$mode"
    t1=$(date +%s.%N)
    echo "BENCH default_protocol_${mode}_wall_s $(awk "BEGIN{printf \"%.2f\", $t1-$t0}") s"
  done
  rm -rf "$tmp"
fi

# ---- Whole-process throughput and memory (issue #11; docs/simulation.md, "Throughput") ----
# The default protocol (2 conditions x 10 runs x 3000 iterations) without pictures, as a user runs
# it, median of 3: with the default --jobs (the machine's cores) and with --jobs 1. Then the peak
# resident memory of one 10^6-iteration run with its trace streamed to a file, and the CSV number
# formatter checked against printf and strtod on 10^7 values.
median3() { sort -n | sed -n 2p; }
if [ -x "$BUILD/bin/paint_sim" ]; then
  tmp=$(mktemp -d)
  protocol_wall() { # extra paint_sim options; prints the median wall time of 3 runs
    for i in 1 2 3; do
      rm -rf "$tmp/p"
      t0=$(date +%s.%N)
      "$BUILD/bin/paint_sim" --quiet --no-render "$@" --out "$tmp/p"
      t1=$(date +%s.%N)
      awk "BEGIN{printf \"%.3f\n\", $t1-$t0}"
    done | median3
  }
  w=$(protocol_wall)
  iters=$(awk -F, 'NR > 1 {n += $4} END {print n}' "$tmp/p/summary.csv")
  echo "BENCH protocol_no_render_wall_s $w s"
  echo "BENCH protocol_iterations_per_s $(awk "BEGIN{printf \"%.0f\", $iters/$w}") iter/s"
  w1=$(protocol_wall --jobs 1)
  echo "BENCH protocol_iterations_per_s_jobs1 $(awk "BEGIN{printf \"%.0f\", $iters/$w1}") iter/s"
  rss=$(/usr/bin/python3 -c '
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)' \
    "$BUILD/bin/paint_sim" --quiet --no-render --condition adaptive --runs 1 --iterations 1000000 --out "$tmp/long")
  echo "BENCH long_run_peak_rss_mib $(awk "BEGIN{printf \"%.1f\", $rss/1024}") MiB"
  # Issue #22.2: the default protocol with pictures against without (median of 3 each, target <= 1.5), and a
  # 10^6-iteration run with pictures (target <= 64 MiB).
  wr=$(for i in 1 2 3; do
      rm -rf "$tmp/r"; t0=$(date +%s.%N); "$BUILD/bin/paint_sim" --quiet --out "$tmp/r"; t1=$(date +%s.%N)
      awk "BEGIN{printf \"%.3f\n\", $t1-$t0}"; done | median3)
  echo "BENCH protocol_pictures_vs_no_pictures_wall $(awk "BEGIN{printf \"%.2f\", $wr/$w}") x (target <= 1.5)"
  rss=$(/usr/bin/python3 -c '
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)' \
    "$BUILD/bin/paint_sim" --quiet --trace none --condition adaptive --runs 1 --iterations 1000000 --out "$tmp/longp")
  echo "BENCH long_run_pictures_peak_rss_mib $(awk "BEGIN{printf \"%.1f\", $rss/1024}") MiB (target <= 64)"
  # Issue #22.3: the closed loop on one core (paint_sim, both conditions, one run of 3000 iterations each) against
  # the pure-Python point-mass pen of the same protocol, CPU seconds of each whole process (target >= 2.5).
  if [ -f "$BUILD/python/dacpaint/__init__.py" ]; then
    cpu() { /usr/bin/python3 -c '
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(r.ru_utime + r.ru_stime)' "$@"; }
    c_s=$(for i in 1 2 3; do cpu "$BUILD/bin/paint_sim" --quiet --jobs 1 --runs 1 --no-render --trace none --out "$tmp/pm"; done | median3)
    py_s=$(for i in 1 2 3; do PYTHONPATH="$BUILD/python" cpu /usr/bin/python3 python/examples/point_mass_pen.py; done | median3)
    echo "BENCH closed_loop_vs_python_point_mass $(awk "BEGIN{printf \"%.2f\", $py_s/$c_s}") x (target >= 2.5)"
  fi
  rm -rf "$tmp"
fi
if [ -x "$BUILD/tests/test_num" ]; then
  log=$(mktemp)
  if DP_NUM_TEST_VALUES=10000000 "$BUILD/tests/test_num" >"$log" 2>&1; then
    echo "BENCH num_format_csv_values_checked 10000000 values"
    rm -f "$log"
  else
    echo "bench: test_num failed on 10^7 values (DP_NUM_TEST_VALUES=10000000 $BUILD/tests/test_num): $log" >&2
    exit 1
  fi
fi
# ---- end of the whole-process block ----

# Executed instructions per controller step on each emulated microcontroller (QEMU trace, mk/cross.mk).
if [ -f build/cross/bench/manifest ]; then
  sh scripts/cross_bench.sh
fi

# ---- Sweeps that scale (issue #22.4; docs/sweep.md, "At scale") ----
# A 10^5-point synthetic sweep folder gathered (time, peak memory), and a point's cost beyond its runs.
if [ -x "$BUILD/bin/paint_sweep" ] && [ -x "$BUILD/bin/paint_sim" ]; then
  sh scripts/sweep_scale.sh "$BUILD/bin"
fi
