#!/usr/bin/env python3
"""make study-vision (issue #24): the seen CS against the given CS on three shapes, and the perception's error.

    study_vision.py BIN_DIR WORK_DIR OUT_MD

Runs paint_sim with cs.source geometry and camera on the square, a circle and the concave U (RUNS runs per
condition, 3000 iterations), then one adaptive run per setting of the pixel noise and the ink width on the
square; reads the traces and summaries and writes the tables to OUT_MD (docs/vision.md includes them).
"""
import csv
import os
import statistics as st
import subprocess
import sys

RUNS = 3
THRESHOLDS = [0.005, 0.010, 0.015, 0.020, 0.025]
SHAPES = {
    "square": "shape: {type: square, center: [0.0, 0.0], size: 0.10}\n",
    "circle": "shape: {type: circle, center: [0.0, 0.0], size: 0.10}\n",
    "concave": ("workspace: {home: [-0.03, 0.0]}\nshape: {type: polygon, vertices: [[-0.05, -0.08], [0.05, -0.08], "
                "[0.05, -0.03], [-0.01, -0.03], [-0.01, 0.03], [0.05, 0.03], [0.05, 0.08], [-0.05, 0.08]]}\n"),
}


def run(bin_dir, work, name, yaml_text, runs, conditions="both"):
    out = os.path.join(work, name)
    cfg = os.path.join(work, name + ".yaml")
    with open(cfg, "w") as f:
        f.write(yaml_text)
    subprocess.run([os.path.join(bin_dir, "paint_sim"), "--config", cfg, "--out", out, "--runs", str(runs),
                    "--condition", conditions, "--no-render", "--quiet", "--jobs", "2"], check=True)
    return out


def summary(out):
    with open(os.path.join(out, "summary.csv")) as f:
        return list(csv.DictReader(f))


def trace_errors(path):
    errs, agree, n, seen = [], 0, 0, 0
    with open(path) as f:
        for r in csv.DictReader(f):
            d, ds, s = float(r["d"]), float(r["d_seen"]), int(r["seen"])
            n += 1
            seen += s
            agree += all((d < t) == (ds < t) for t in THRESHOLDS)
            if d < 0.03 and s:
                errs.append((d, ds - d))
    return errs, agree / n, seen / n


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * (len(v) - 1)))] if v else float("nan")


def ratio(rows):
    """The adaptive/reactive feedback ratio: mean us_frac of the adaptive runs over the reactive runs'."""
    a = [float(r["us_frac"]) for r in rows if r["condition"] == "adaptive"]
    x = [float(r["us_frac"]) for r in rows if r["condition"] == "reactive"]
    return st.mean(a) / st.mean(x) if x and st.mean(x) > 0 else float("nan")


def mean_of(rows, key, cond="adaptive"):
    v = [float(r[key]) for r in rows if r["condition"] == cond and float(r[key]) >= 0]
    return st.mean(v) if v else float("nan")


def main(argv):
    bin_dir, work, out_md = argv[1:4]
    os.makedirs(work, exist_ok=True)
    lines = ["| shape | CS from | feedback ratio adaptive/reactive | first anticipation | spill (adaptive) | "
             "median \\|d_seen - d\\| (< 3 cm) | p99 | CS bits agree | pen seen |", "|---|---|---|---|---|---|---|---|---|"]
    for shape, text in SHAPES.items():
        res = {}
        for source in ("geometry", "camera"):
            o = run(bin_dir, work, "%s_%s" % (shape, source), text + "cs: {source: %s}\n" % source, RUNS)
            rows = summary(o)
            res[source] = rows
            extra = ["", "", "", ""]
            if source == "camera":
                errs, agrees, seens = [], [], []
                for c in ("reactive", "adaptive"):
                    for k in range(RUNS):
                        e, a, s = trace_errors(os.path.join(o, "trace_%s_%d.csv" % (c, k)))
                        errs += [abs(x[1]) for x in e]
                        agrees.append(a)
                        seens.append(s)
                extra = ["%.2f mm" % (1e3 * st.median(errs)), "%.2f mm" % (1e3 * pct(errs, 0.99)),
                         "%.1f %%" % (100 * st.mean(agrees)), "%.1f %%" % (100 * st.mean(seens))]
            lines.append("| %s | %s | %.3f | %.0f | %.3f | %s |" % (shape, source, ratio(rows),
                         mean_of(rows, "first_anticipation"), mean_of(rows, "spill"), " | ".join(extra)))
        rg, rc = ratio(res["geometry"]), ratio(res["camera"])
        lines.append("| %s | camera / geometry | %+.0f %% | | | | | | |" % (shape, 100 * (rc / rg - 1)))
    # Error against distance to the border (the square, the camera runs above).
    o = os.path.join(work, "square_camera")
    by = {}
    for c in ("reactive", "adaptive"):
        for k in range(RUNS):
            for d, e in trace_errors(os.path.join(o, "trace_%s_%d.csv" % (c, k)))[0]:
                by.setdefault(int(d / 0.005), []).append(e)
    lines += ["", "| true distance to the border | iterations | mean d_seen - d | median \\|error\\| | p99 |",
              "|---|---|---|---|---|"]
    for b in sorted(by):
        v = by[b]
        lines.append("| %d-%d mm | %d | %+.2f mm | %.2f mm | %.2f mm |" % (5 * b, 5 * b + 5, len(v), 1e3 * st.mean(v),
                     1e3 * st.median([abs(x) for x in v]), 1e3 * pct([abs(x) for x in v], 0.99)))
    # Against the pixel noise and the ink width (one adaptive run each, the square).
    lines += ["", "| setting | median \\|error\\| (< 3 cm) | p99 | CS bits agree | feedback us_frac (adaptive) |",
              "|---|---|---|---|---|"]
    for key, vals in (("noise", [0, 2, 6, 12]), ("ink_width", [0.0015, 0.003, 0.006])):
        for v in vals:
            o = run(bin_dir, work, "sq_%s_%g" % (key, v), SHAPES["square"] + "cs: {source: camera}\ncamera: {%s: %g}\n"
                    % (key, v), 1, "adaptive")
            e, a, _ = trace_errors(os.path.join(o, "trace_adaptive_0.csv"))
            ab = [abs(x[1]) for x in e]
            lines.append("| camera.%s = %g | %.2f mm | %.2f mm | %.1f %% | %.3f |" % (key, v, 1e3 * st.median(ab),
                         1e3 * pct(ab, 0.99), 100 * a, float(summary(o)[0]["us_frac"])))
    with open(out_md + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(out_md + ".tmp", out_md)
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv)
