#!/usr/bin/env python3
"""Tests scripts/sweep_rank.py: pooled width moments equal those of the runs' episodes put together, and the ranking."""
import csv, io, math, os, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
RANK = os.path.join(HERE, "..", "scripts", "sweep_rank.py")
HEAD = "point,cerebellum.k_noi,condition,run,seed,iterations,us_episodes,us_width_mean,us_width_std,us_frac_last,first_anticipation\n"


def run_row(point, k, cond, run, widths, us_frac):
    n = len(widths)
    m = sum(widths) / n
    sd = math.sqrt(sum((w - m) ** 2 for w in widths) / (n - 1)) if n > 1 else 0.0
    return "%d,%s,%s,%d,1,100,%d,%.6f,%.6f,%s,%d\n" % (point, k, cond, run, n, m, sd, us_frac, 100 + 10 * run)


def main():
    fails = checks = 0
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "sweep.csv")
        with open(path, "w") as f:
            f.write(HEAD)
            # Point 0: reactive widths 10,20,30 | 40 (pooled 25, std sqrt(500/3)); adaptive 10 | 12, 14.
            f.write(run_row(0, "0.1", "reactive", 0, [10, 20, 30], 0.2))
            f.write(run_row(0, "0.1", "reactive", 1, [40], 0.2))
            f.write(run_row(0, "0.1", "adaptive", 0, [10], 0.1))
            f.write(run_row(0, "0.1", "adaptive", 1, [12, 14], 0.1))
            # Point 1: reactive 40 everywhere, adaptive 14: the target itself.
            f.write(run_row(1, "0.9", "reactive", 0, [40, 40], 0.2))
            f.write(run_row(1, "0.9", "adaptive", 0, [14, 14], 0.05))
            f.write(run_row(1, "0.9", "adaptive", 1, [14], 0.05))
        out = subprocess.run([sys.executable, RANK, path, "reactive.width_mean=40", "adaptive.width_mean=14",
                              "reactive.width_std=0/1", "width_ratio=2.857", "feedback_ratio=0.25", "first_anticipation=105"],
                             check=True, capture_output=True, text=True).stdout
        rows = list(csv.DictReader(io.StringIO(out)))

        def check(what, ok):
            nonlocal fails, checks
            checks += 1
            print("  %s  %s" % ("ok  " if ok else "FAIL", what))
            fails += not ok

        check("best point first (point 1 is the target)", rows[0]["point"] == "1" and rows[0]["rank"] == "1")
        p0 = rows[1]
        check("pooled mean of 10,20,30,40 is 25", abs(float(p0["reactive.width_mean"]) - 25) < 1e-4)
        check("pooled sample std of 10,20,30,40", abs(float(p0["reactive.width_std"]) - math.sqrt(500 / 3)) < 1e-4)
        check("adaptive pooled mean of 10,12,14 is 12", abs(float(p0["adaptive.width_mean"]) - 12) < 1e-4)
        check("width_ratio 25/12", abs(float(p0["width_ratio"]) - 25 / 12) < 1e-4)
        check("feedback_ratio 0.1/0.2", abs(float(p0["feedback_ratio"]) - 0.5) < 1e-6)
        check("point 1 distance ~ 0", float(rows[0]["distance"]) < 1e-6)
        check("first_anticipation: the adaptive runs' median (100, 110)", float(p0["first_anticipation"]) == 105)
        check("the swept column is kept", rows[0]["cerebellum.k_noi"] == "0.9")
    # A CUnit-style row (tests total ran passed failed inactive): make test's closing line counts the checks.
    print("              tests  %6d %6d %6d %6d %6d" % (checks, checks, checks - fails, fails, 0))
    print("sweep_rank: %s" % ("FAILED" if fails else "ok"))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
