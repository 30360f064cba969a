#!/bin/sh
# One small sweep run three ways, on the local cores, under GNU parallel and as a SLURM array on a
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

cat >"$tmp/spec.yaml" <<SPEC
base: $top/configs/default.yaml
set:
  experiment: {iterations: 200, runs: 2}
axes:
  cerebellum.k_noi: [0.1, 0.9]
  teacher.delay_on: [[0.2, 0.05], [0.4, 0.1]]
SPEC
sweep="$bin/paint_sweep --spec $tmp/spec.yaml --quiet"

echo "== sweep engines (in $tmp)"
check "local, 2 jobs" $sweep --out "$tmp/local" --jobs 2
check "local rerun runs no point" sh -c "before=\$(ls -l --time-style=+%s.%N '$tmp'/local/points/*/summary.csv); \
    $bin/paint_sweep --spec '$tmp/spec.yaml' --out '$tmp/local' 2>'$tmp/rerun.err' && \
    grep -q '4/4 points done (4 were already)' '$tmp/rerun.err' && \
    [ \"\$before\" = \"\$(ls -l --time-style=+%s.%N '$tmp'/local/points/*/summary.csv)\" ]"

mkdir -p "$tmp/home"
check "GNU parallel plan" $sweep --out "$tmp/parallel" --plan
# parallel keeps files under ~/.parallel: HOME is this test's folder.
check "GNU parallel run" sh -c "HOME='$tmp/home' parallel --will-cite -j 2 < '$tmp/parallel/jobs.txt'"
check "GNU parallel gather" $sweep --out "$tmp/parallel" --gather

check "SLURM cluster up" "$top/scripts/local-slurm" up "$tmp/slurm"
check "SLURM plan (chunks of 3)" $sweep --out "$tmp/slurm_out" --plan --chunk 3
check "sbatch --wait" sh -c "SLURM_CONF='$tmp/slurm/slurm.conf' timeout 300 sbatch --wait '$tmp/slurm_out/slurm.sh'"
check "SLURM gather" $sweep --out "$tmp/slurm_out" --gather
"$top/scripts/local-slurm" down "$tmp/slurm" >/dev/null 2>&1

check "local == GNU parallel (sweep.csv)" cmp "$tmp/local/sweep.csv" "$tmp/parallel/sweep.csv"
check "local == SLURM (sweep.csv)" cmp "$tmp/local/sweep.csv" "$tmp/slurm_out/sweep.csv"
check "sweep.csv has 4 points x 2 conditions x 2 runs" sh -c "[ \$(wc -l < '$tmp/local/sweep.csv') -eq 17 ]"
for m in us_frac_last us_width_mean anticipations spill; do
    check "plot sweep_$m.png" test -s "$tmp/local/sweep_$m.png"
done
# A CUnit-style row (tests total ran passed failed inactive): make test's closing line counts the checks.
printf '              tests  %6d %6d %6d %6d %6d\n' $n_checks $n_checks $((n_checks - n_failed)) $n_failed 0
if [ $fail -ne 0 ]; then
    echo "sweep engines: FAILED"
    exit 1
fi
echo "sweep engines: local, GNU parallel and SLURM agree"
