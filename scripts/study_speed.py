#!/usr/bin/python3
"""The speed study (issue #26.4): weights trained at the default move_time, continued at other speeds, against fresh runs.

Usage: study_speed.py BIN_DIR OUT_DIR DOC_MD SVG
Trains one adaptive run of configs/default.yaml (3000 iterations, seed 1) and saves its cerebellum; then, at each
move_time factor (and at other control periods), runs 10 adaptive runs (seeds 101-110) fresh and 10 continuing from
the saved weights (--load-weights), and compares the feedback (share of iterations with US > 0, and episodes) in the
first 300 iterations, the anticipations and the spill (first 300 iterations and whole 3000-iteration runs).
Writes the table between the study-speed markers of DOC_MD and a figure to SVG.
"""
import csv
import os
import subprocess
import sys

from study_util import write_whole, replace_block

FACTORS = (0.5, 0.75, 1.0, 1.5, 2.0)
PERIODS = (0.01, 0.04)  # s; the default is 0.02
RUNS, SEED = 10, 101
BASE_MOVE = 0.5


def run(bin_dir, out, overlay, iterations, load=None, save=None, runs=RUNS, seed=SEED):
    os.makedirs(out, exist_ok=True)
    cfg = os.path.join(out, "case.yaml")
    with open(cfg, "w") as f:
        f.write(overlay + "\n")
    cmd = [os.path.join(bin_dir, "paint_sim"), "--config", cfg, "--out", out, "--condition", "adaptive", "--runs",
           str(runs), "--seed", str(seed), "--iterations", str(iterations), "--no-render", "--quiet", "--trace",
           "none", "--jobs", "1"]
    if load:
        cmd += ["--load-weights", load]
    if save:
        cmd += ["--save-weights", save]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "failed"
    with open(os.path.join(out, "summary.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["condition"] == "adaptive"]
    return rows, None


def mean(rows, col):
    return sum(float(r[col]) for r in rows) / len(rows)


def case(bin_dir, out_dir, tag, overlay, weights):
    """Fresh and continued runs of one speed: {fresh|loaded: {us300, ep300, ant300, ant, spill}} or an error."""
    res = {}
    for kind, load in (("fresh", None), ("loaded", weights)):
        short, err = run(bin_dir, os.path.join(out_dir, tag, kind, "300"), overlay, 300, load)
        if err:
            return None, err
        full, err = run(bin_dir, os.path.join(out_dir, tag, kind, "3000"), overlay, 3000, load)
        if err:
            return None, err
        res[kind] = {"us300": mean(short, "us_frac"), "ep300": mean(short, "us_episodes"),
                     "ant300": mean(short, "anticipations"), "ant": mean(full, "anticipations"),
                     "spill": mean(full, "spill"), "us_last": mean(full, "us_frac_last")}
    return res, None


def svg_plot(results, path):
    """Feedback share in the first 300 iterations, fresh and continued, per speed."""
    W, H, left, bottom, top = 760, 320, 60, 60, 20
    ymax = max(max(r["fresh"]["us300"], r["loaded"]["us300"]) for _, r, _ in results if r) * 1.15
    bw = (W - left - 20) / len(results)
    y = lambda v: top + (H - top - bottom) * (1 - v / ymax)
    s = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="11">'
         % (W, H), '<rect width="100%" height="100%" fill="white"/>']
    t = 0.0
    while t <= ymax:
        s.append('<line x1="%d" x2="%d" y1="%.1f" y2="%.1f" stroke="#ddd"/>' % (left, W - 20, y(t), y(t)))
        s.append('<text x="%d" y="%.1f" text-anchor="end">%.2f</text>' % (left - 5, y(t) + 4, t))
        t += 0.05
    s.append('<text x="14" y="%d" transform="rotate(-90 14 %d)" text-anchor="middle">share of the first 300 '
             'iterations with feedback</text>' % ((H - bottom) // 2, (H - bottom) // 2))
    for i, (name, r, _) in enumerate(results):
        cx = left + i * bw + bw / 2
        s.append('<text x="%.1f" y="%d" text-anchor="middle">%s</text>' % (cx, H - bottom + 16, name))
        if not r:
            continue
        for j, (k, colour) in enumerate((("fresh", "#d62728"), ("loaded", "#1f77b4"))):
            v = r[k]["us300"]
            x = left + i * bw + bw * (0.15 + 0.35 * j)
            s.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="%s"/>'
                     % (x, y(v), bw * 0.3, y(0) - y(v), colour))
    s.append('<rect x="%d" y="%d" width="10" height="10" fill="#d62728"/><text x="%d" y="%d">fresh</text>'
             % (W - 250, top, W - 235, top + 9))
    s.append('<rect x="%d" y="%d" width="10" height="10" fill="#1f77b4"/><text x="%d" y="%d">continued from weights '
             'trained at 0.5 s</text>' % (W - 190, top + 14, W - 175, top + 23))
    s.append("</svg>")
    write_whole(path, "\n".join(s) + "\n")


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    bin_dir, out_dir, doc, svg = sys.argv[1:]
    os.makedirs(out_dir, exist_ok=True)
    weights = os.path.join(out_dir, "trained.cereb")
    _, err = run(bin_dir, os.path.join(out_dir, "train"), "", 3000, save=weights, runs=1, seed=1)
    if err:
        sys.exit("study_speed.py: training: " + err)
    results = []
    for f in FACTORS:
        r, err = case(bin_dir, out_dir, "move_%.2f" % f, "reactive: {move_time: %g}" % (BASE_MOVE * f), weights)
        results.append(("%.2g× (%.3g s)" % (f, BASE_MOVE * f), r, err))
        print("study-speed: move_time x%.2f %s" % (f, err or "done"), flush=True)
    for p in PERIODS:
        r, err = case(bin_dir, out_dir, "period_%g" % p, "experiment: {period: %g}" % p, weights)
        results.append(("period %g s" % p, r, err))
        print("study-speed: period %g %s" % (p, err or "done"), flush=True)

    head = ("| speed | feedback, first 300 it.: fresh → continued (ratio) | US episodes, first 300 | "
            "anticipations, first 300 | anticipations, 3000 it. | spill, 3000 it. | feedback, last third |")
    lines = ["<!-- study-speed:begin (written by `make study-speed`; do not edit by hand) -->", "",
             "Weights: one adaptive run of configs/default.yaml (move_time 0.5 s, period 20 ms, 3000 iterations, seed 1),"
             " saved with `--save-weights`. Each speed: 10 adaptive runs (seeds 101-110) fresh and 10 continuing with "
             "`--load-weights`, 300 and 3000 iterations; means over runs; fresh → continued.", "", head,
             "|---|---|---|---|---|---|---|"]
    for name, r, err in results:
        if not r:
            lines.append("| %s | not run: %s | | | | | |" % (name, err.replace("|", "/")))
            continue
        a, b = r["fresh"], r["loaded"]
        ratio = b["us300"] / a["us300"] if a["us300"] else float("nan")
        lines.append("| %s | %.3f → %.3f (%.2f) | %.1f → %.1f | %.1f → %.1f | %.1f → %.1f | %.3f → %.3f | %.3f → %.3f |"
                     % (name, a["us300"], b["us300"], ratio, a["ep300"], b["ep300"], a["ant300"], b["ant300"],
                        a["ant"], b["ant"], a["spill"], b["spill"], a["us_last"], b["us_last"]))
    lines += ["", "![feedback in the first 300 iterations, fresh and continued](img/study_speed.svg)", "",
              "<!-- study-speed:end -->"]
    replace_block(doc, "study-speed", lines)
    svg_plot(results, svg)
    print("study-speed: %s and %s written" % (doc, svg))


if __name__ == "__main__":
    main()
