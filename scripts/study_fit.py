#!/usr/bin/python3
"""The fit (issue #26.3): a Latin hypercube search of the person teacher's parameters against Figs. 3 and 4.

Usage: study_fit.py BIN_DIR OUT_DIR DOC_MD FIT_YAML
Searches configs/paper.yaml's teacher with paint_sweep (sample: lhs), ranks the points with sweep_rank.py against
Fig. 3's pooled widths (reactive 40.4 ± 33.0, adaptive 14.0 ± 2.6 iterations), the feedback ratio and the first
anticipation; writes the best point as FIT_YAML; validates it on 30 seeds never searched (1001-1030) and on the 6 cm
circle and the concave L and U (10 + 10 runs each); writes the study-fit block of DOC_MD.
"""
import csv
import io
import math
import os
import resource
import subprocess
import sys
import time

from study_util import replace_block

POINTS, RUNS, SEED, LHS_SEED = 96, 4, 1, 26
TARGETS = ["reactive.width_mean=40.4", "reactive.width_std=33.0", "adaptive.width_mean=14.0",
           "adaptive.width_std=2.6", "feedback_ratio=0.25/0.25", "first_anticipation=154/400"]
RANGES = [  # key, range, what
    ("teacher.intensity[0]", "[0.2, 0.9]", "grip mean"),
    ("teacher.intensity[1]", "[0.02, 0.4]", "grip spread (std)"),
    ("teacher.delay_off[0]", "[0.1, 0.4]", "release delay mean, s"),
    ("teacher.delay_off[1]", "[0.02, 0.12]", "release delay std, s"),
    ("teacher.delay_on[0]", "[0.15, 0.45]", "grasp delay mean, s"),
    ("teacher.delay_on[1]", "[0.02, 0.15]", "grasp delay std, s"),
    ("teacher.insist", "[0.3, 10, log]", "insist time constant, s"),
    ("teacher.commit", "[0, 1]", "commit to a seen crossing"),
]
SHAPES = [
    ("circle d 6 cm", "shape: {type: circle, center: [0.0, 0.0], size: 0.06}"),
    ("concave L", "shape: {type: polygon, vertices: [[-0.05, -0.06], [0.05, -0.06], [0.05, 0.0], "
     "[0.0, 0.0], [0.0, 0.06], [-0.05, 0.06]]}\nworkspace: {home: [-0.025, -0.03]}"),
    ("concave U, off centre", "shape: {type: polygon, vertices: [[-0.06, -0.12], [0.06, -0.12], [0.06, 0.0], "
     "[0.02, 0.0], [0.02, -0.06], [-0.02, -0.06], [-0.02, 0.0], [-0.06, 0.0]]}\nworkspace: {home: [-0.04, -0.09]}"),
]
STATS = ["reactive.width_mean", "reactive.width_std", "adaptive.width_mean", "adaptive.width_std", "width_ratio",
         "feedback_ratio", "first_anticipation"]


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def rank(sweep_csv, targets, top=None):
    here = os.path.dirname(os.path.abspath(__file__))
    cmd = [sys.executable, os.path.join(here, "sweep_rank.py"), sweep_csv] + targets
    if top:
        cmd += ["--top", str(top)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(out)))


def stats_of(bin_dir, d, config, overlay, runs, seed):
    """The ranking statistics of config with overlay on top (a one-point paint_sweep: set merges maps as a file would)."""
    os.makedirs(d, exist_ok=True)
    spec = os.path.join(d, "case.yaml")
    with open(spec, "w") as f:
        f.write("base: %s\nset:\n  experiment: {runs: %d, seed: %d}\n" % (os.path.abspath(config), runs, seed))
        for line in overlay.splitlines():
            f.write("  " + line + "\n")
        f.write("keep: summary\n")
    subprocess.run([os.path.join(bin_dir, "paint_sweep"), "--spec", spec, "--out", os.path.join(d, "out"), "--quiet"],
                   check=True)
    return rank(os.path.join(d, "out", "sweep.csv"), ["%s=1" % s for s in STATS])[0]


def fmt(x, p=1):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return "–"
    return "–" if math.isnan(v) or math.isinf(v) else "%.*f" % (p, v)


def row(name, s):
    rm, rs, am, as_ = (float(s[k]) if s.get(k) else float("nan") for k in STATS[:4])
    return "| %s | %s ± %s (%s) | %s ± %s (%s) | %s | %s | %s |" % (
        name, fmt(rm), fmt(rs), fmt(rs / rm, 2), fmt(am), fmt(as_), fmt(as_ / am, 2), fmt(rm / am, 2),
        fmt(s.get("feedback_ratio"), 2), fmt(s.get("first_anticipation"), 0))


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    bin_dir, out_dir, doc, fit_yaml = sys.argv[1:]
    top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    os.makedirs(out_dir, exist_ok=True)
    spec = os.path.join(out_dir, "fit.yaml")
    with open(spec, "w") as f:
        f.write("base: %s\nset: {experiment: {runs: %d, seed: %d}}\nkeep: summary\n"
                "sample: {method: lhs, points: %d, seed: %d}\nranges:\n" % (
                    os.path.join(top, "configs", "paper.yaml"), RUNS, SEED, POINTS, LHS_SEED))
        for k, r, _ in RANGES:
            f.write("  %s: %s\n" % (k, r))
    t0, c0 = time.time(), children_cpu()
    subprocess.run([os.path.join(bin_dir, "paint_sweep"), "--spec", spec, "--out", os.path.join(out_dir, "sweep"),
                    "--quiet"], check=True)
    search_wall, search_cpu = time.time() - t0, children_cpu() - c0
    ranked = rank(os.path.join(out_dir, "sweep", "sweep.csv"), TARGETS)
    best = ranked[0]
    print("study-fit: best point %s, distance %s" % (best["point"], best["distance"]), flush=True)
    best_cfg = os.path.join(out_dir, "sweep", "points", best["point"].zfill(4), "config.yaml")

    # configs/paper_fit.yaml: paper.yaml with the fitted teacher (the best point's merged config, as written).
    with open(best_cfg) as f:
        merged = f.read()
    header = ("# The person teacher fitted to Figs. 3 and 4 (issue #26, `make study-fit`; docs/comparison.md, \"The fit\"):\n"
              "# configs/paper.yaml with the teacher of the best of %d Latin-hypercube points (seed %d) over %s.\n"
              % (POINTS, LHS_SEED, ", ".join(k for k, _, _ in RANGES)))
    tmp = fit_yaml + ".tmp"
    with open(tmp, "w") as f:
        f.write(header + merged)
    os.replace(tmp, fit_yaml)

    val = [("square, seeds 1001-1030 (30 + 30 runs)", stats_of(bin_dir, os.path.join(out_dir, "val_seeds"), fit_yaml,
                                                                  "", 30, 1001))]
    for name, overlay in SHAPES:
        tag = "val_" + "".join(c if c.isalnum() else "_" for c in name)
        val.append(("%s (10 + 10 runs, seeds 1001-1010)" % name,
                    stats_of(bin_dir, os.path.join(out_dir, tag), fit_yaml, overlay, 10, 1001)))
    paper = stats_of(bin_dir, os.path.join(out_dir, "paper_seeds"), os.path.join(top, "configs", "paper.yaml"), "",
                     30, 1001)

    fitted = ["| %s | %s | %s |" % (k, w, best[k]) for k, _, w in RANGES]
    head = ("| case | reactive width (σ/mean) | adaptive width (σ/mean) | ratio | feedback A/R | "
            "first anticipation (median) |")
    lines = ["<!-- study-fit:begin (written by `make study-fit`; do not edit by hand) -->", "",
             "**Search**: %d Latin-hypercube points (seed %d) over %d parameters of configs/paper.yaml's teacher, "
             "%d + %d runs of 3000 iterations each (seeds %d-%d): %d runs, %.2g iterations, %.0f s CPU "
             "(%.0f s wall on the shared 2-core machine). Ranked by Σ((stat − target)/scale)² over: %s "
             "(scale: the target unless after /)." % (
                 POINTS, LHS_SEED, len(RANGES), RUNS, RUNS, SEED, SEED + RUNS - 1, POINTS * RUNS * 2,
                 POINTS * RUNS * 2 * 3000.0, search_cpu, search_wall, ", ".join("`%s`" % t for t in TARGETS)), "",
             "Best point %s (distance %s; the next: %s). Fitted values (configs/paper_fit.yaml):" % (
                 best["point"], best["distance"], ", ".join(r["distance"] for r in ranked[1:4])), "",
             "| key | what | fitted |", "|---|---|---|"] + fitted + [
             "", "**Validation** (seeds and shapes never searched; the first two rows for reference):", "", head,
             "|---|---|---|---|---|---|",
             "| paper (Fig. 3) | 40.4 ± 33.0 (0.82) | 14.0 ± 2.6 (0.19) | 2.89 | – | – |",
             row("best point on the search seeds %d-%d" % (SEED, SEED + RUNS - 1), best),
             row("configs/paper.yaml, seeds 1001-1030", paper)] + [row(n, s) for n, s in val] + [
             "", "<!-- study-fit:end -->"]
    replace_block(doc, "study-fit", lines)
    print("study-fit: %s and %s written" % (doc, fit_yaml))


if __name__ == "__main__":
    main()
