#!/bin/sh
# Two small sweeps (a grid, a Latin hypercube sample) each run three ways, on the local cores, under GNU parallel and as a SLURM array on a
# one-node cluster (scripts/local-slurm): the three sweep.csv must be byte-identical, and a rerun
# of the finished local sweep must run no point. Usage: tests/test_sweep_engines.sh BIN_DIR
set -u
bin=$(cd "${1:-build/bin}" && pwd)
top=$(pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dp_sweep_engines.XXXXXX") || exit 1
fail=0
n_checks=0
n_failed=0
# Whatever happens, the cluster stops and the folder goes.
cleanup() {
    "$top/scripts/local-slurm" down "$tmp/slurm" >/dev/null 2>&1 || true
    rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

check() { # description, then the command
    what=$1
    shift
    n_checks=$((n_checks + 1))
    if "$@" >"$tmp/last.log" 2>&1; then
        echo "  ok    $what"
    else
        echo "  FAIL  $what"
        sed 's/^/        /' "$tmp/last.log" | tail -n 20
        fail=1
        n_failed=$((n_failed + 1))
    fi
}

cat >"$tmp/grid.yaml" <<SPEC
base: $top/configs/default.yaml
set:
  experiment: {iterations: 200, runs: 2}
axes:
  cerebellum.k_noi: [0.1, 0.9]
  teacher.delay_on: [[0.2, 0.05], [0.4, 0.1]]
SPEC
# A sampled spec (docs/sweep.md, "Sampling"): the drawn points run and gather alike on every engine.
cat >"$tmp/sample.yaml" <<SPEC
base: $top/configs/default.yaml
set:
  experiment: {iterations: 150, runs: 1}
sample: {method: lhs, points: 4, seed: 3}
ranges:
  cerebellum.k_noi: [0.1, 1.0]
  cerebellum.eta: [0.001, 0.01, log]
  cerebellum.replicas: [4, 12]
  teacher.delay_on[0]: [0.2, 0.5]
SPEC

echo "== sweep engines (in $tmp)"
check "SLURM cluster up" "$top/scripts/local-slurm" up "$tmp/slurm"
for kind in grid sample; do
    sweep="$bin/paint_sweep --spec $tmp/$kind.yaml --quiet"
    out="$tmp/$kind"
    check "$kind: local, 2 jobs" $sweep --out "$out/local" --jobs 2
    check "$kind: local rerun runs no point" sh -c "before=\$(ls -l --time-style=+%s.%N '$out'/local/points/*/summary.csv); \
        $bin/paint_sweep --spec '$tmp/$kind.yaml' --out '$out/local' 2>'$tmp/rerun.err' && \
        grep -q '4/4 points done (4 were already)' '$tmp/rerun.err' && \
        [ \"\$before\" = \"\$(ls -l --time-style=+%s.%N '$out'/local/points/*/summary.csv)\" ]"

    mkdir -p "$tmp/home"
    check "$kind: GNU parallel plan" $sweep --out "$out/parallel" --plan
    # parallel keeps files under ~/.parallel: HOME is this test's folder.
    check "$kind: GNU parallel run" sh -c "HOME='$tmp/home' parallel --will-cite -j 2 < '$out/parallel/jobs.txt'"
    check "$kind: GNU parallel gather" $sweep --out "$out/parallel" --gather

    check "$kind: SLURM plan (chunks of 3)" $sweep --out "$out/slurm_out" --plan --chunk 3
    check "$kind: sbatch --wait" sh -c "SLURM_CONF='$tmp/slurm/slurm.conf' timeout 300 sbatch --wait '$out/slurm_out/slurm.sh'"
    check "$kind: SLURM gather" $sweep --out "$out/slurm_out" --gather

    check "$kind: local == GNU parallel (sweep.csv)" cmp "$out/local/sweep.csv" "$out/parallel/sweep.csv"
    check "$kind: local == SLURM (sweep.csv)" cmp "$out/local/sweep.csv" "$out/slurm_out/sweep.csv"
done
"$top/scripts/local-slurm" down "$tmp/slurm" >/dev/null 2>&1

check "grid: sweep.csv has 4 points x 2 conditions x 2 runs" sh -c "[ \$(wc -l < '$tmp/grid/local/sweep.csv') -eq 17 ]"
for m in us_frac_last us_width_mean anticipations spill; do
    check "grid: plot sweep_$m.png" test -s "$tmp/grid/local/sweep_$m.png"
done
check "sample: sweep.csv has 4 points x 2 conditions x 1 run, a column per range" sh -c \
    "[ \$(wc -l < '$tmp/sample/local/sweep.csv') -eq 9 ] && \
     head -n 1 '$tmp/sample/local/sweep.csv' | grep -q '^point,cerebellum.k_noi,cerebellum.eta,cerebellum.replicas,teacher.delay_on\\[0\\],condition,'"
check "keep: summary by default (no trace files)" sh -c "! ls '$tmp'/grid/local/points/*/trace_*.csv >/dev/null 2>&1"
# A CUnit-style row (tests total ran passed failed inactive): make test's closing line counts the checks.
printf '              tests  %6d %6d %6d %6d %6d\n' $n_checks $n_checks $((n_checks - n_failed)) $n_failed 0
if [ $fail -ne 0 ]; then
    echo "sweep engines: FAILED"
    exit 1
fi
echo "sweep engines: local, GNU parallel and SLURM agree, on a grid and on a sample"
