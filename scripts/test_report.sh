#!/bin/sh
# make test's closing line, from this run's result files (scripts/test_suite.sh): DIR/<pass>/<suite>.res.
# Usage: test_report.sh DIR EXPECTED...  (EXPECTED: pass/suite; one without a result file counts as failed).
# Passes: host, san (the same suites under ASan+UBSan), scripts (every other check). Exits 0 when all passed.
set -u
dir=$1
shift
{
    for e in "$@"; do
        [ -f "$dir/$e.res" ] || echo "$e missing"
    done
    for f in "$dir"/*/*.res; do
        [ -f "$f" ] || continue
        e=${f#"$dir"/}
        echo "${e%.res} $(cat "$f")"
    done
} | awk -v allow="${DP_ALLOW_SKIP:-0}" '
    { pass = $1; sub(/\/.*/, "", pass); if (pass != "host" && pass != "san") pass = "scripts" }
    $2 == "missing" { f[pass]++; bad = bad "\n  " $1 ": no result (not built, or stopped before it ran)"; next }
    {
        p[pass] += $4; f[pass] += $5; skip += $6
        if ($5 > 0) { why = ""; for (i = 8; i <= NF; ++i) why = why " " $i
                      bad = bad "\n  " $1 ": " $5 " failed" (why != "" ? ";" why : "") }
    }
    END {
        note = ""
        if (skip > 0) note = allow == "1" ? " (allowed: DP_ALLOW_SKIP=1)" : " (each failed its test: DP_ALLOW_SKIP=1 allows)"
        printf "tests: host %d passed %d failed, san %d/%d, scripts %d/%d, skipped %d%s\n",
               p["host"], f["host"], p["san"], f["san"], p["scripts"], f["scripts"], skip, note
        if (bad != "") print "dacpaint: make test failed:" bad
        exit (f["host"] + f["san"] + f["scripts"] > 0) ? 1 : 0
    }'
