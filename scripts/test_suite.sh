#!/bin/sh
# make test's runner of one suite: writes DIR/NAME.res, the result line scripts/test_report.sh adds up.
#   test_suite.sh run DIR NAME COMMAND...  runs COMMAND (output into DIR/NAME.log, then shown); the counts come
#                                          from the log's CUnit-style summary row (tests total ran passed failed
#                                          inactive), which it must print: no row, or ran != total, is a failure
#   test_suite.sh check DIR NAME STATUS    one check the caller ran (its exit status STATUS): one test
# A case a suite could not run prints a line with "DP_SKIP:" (tests/support/skip.h, conftest.py): counted as
# skipped. The .res line: total ran passed failed skipped status reason. Exits 0 only when nothing failed.
set -u
mode=$1 dir=$2 name=$3
shift 3
mkdir -p "$dir"
log=$dir/$name.log
res=$dir/$name.res
case $mode in
run)
    "$@" > "$log" 2>&1
    rc=$?
    cat "$log"
    # The last summary row of the log (a suite prints one; a crash before it leaves none).
    row=$(awk '$1 == "tests" && NF >= 6 && $2 ~ /^[0-9]+$/ && $3 ~ /^[0-9]+$/ && $4 ~ /^[0-9]+$/ &&
               $5 ~ /^[0-9]+$/ { r = $2 " " $3 " " $4 " " $5 } END { print r }' "$log")
    skipped=$(grep -c 'DP_SKIP:' "$log")
    ;;
check)
    rc=$1
    row="1 1 $([ "$rc" -eq 0 ] && echo "1 0" || echo "0 1")"
    skipped=0
    ;;
*)
    echo "test_suite.sh: unknown mode '$mode'" >&2
    exit 2
    ;;
esac
set -- $row
if [ $# -ne 4 ]; then
    total=0 ran=0 passed=0 failed=1 why="no summary row in $log"
else
    total=$1 ran=$2 passed=$3 failed=$4 why=""
    if [ "$ran" -ne "$total" ]; then
        failed=$((failed + total - ran))
        why="ran $ran of $total tests"
    fi
    if [ "$rc" -ne 0 ] && [ "$failed" -eq 0 ]; then
        failed=1
        why="exit status $rc with no failed test"
    fi
fi
[ "$rc" -ne 0 ] && [ -z "$why" ] && why="exit status $rc"
echo "$total $ran $passed $failed $skipped $rc $why" > "$res"
if [ "$failed" -ne 0 ]; then
    echo "dacpaint: $name: ${why:-$failed failed}"
    exit 1
fi
exit 0
