#!/usr/bin/python3
"""The direction study (issue #23): nonspecific against directional feedback, reactive and adaptive, four shapes.

Usage: study_direction.py BIN_DIR OUT_DIR DOC_MD IMG_DIR [--jobs N] [--quick]
(--quick: 2 runs of 1500 iterations, a smoke run of the script itself; its figures are not the study's.)
Runs paint_sim (traces kept, one painting per case) for every case below, reads summary.csv and the traces,
computes coverage and spill per window of the run (the same 0.25 mm raster rule as src/experiment/metrics.c,
here at 0.5 mm), and rewrites the block between the study-direction markers of DOC_MD, the figures
IMG_DIR/direction_*.svg and the paintings IMG_DIR/direction/paint_*.png (each file whole or not at all).
"""
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys

import numpy as np

from study_util import write_whole, replace_block

ITER = 6000
RUNS = 10
WINDOW = 500  # iterations per point of the coverage-over-time curves
STROKE = 0.005  # m, DP_STROKE_WIDTH_M
CELL = 0.0005  # m

SHAPES = [
    ("square", {"shape": {"type": "square", "center": [0.0, 0.0], "size": 0.10}}),
    ("circle", {"shape": {"type": "circle", "center": [0.0, 0.0], "size": 0.11}}),
    ("concave L", {"shape": {"type": "polygon", "vertices": [[-0.05, -0.06], [0.05, -0.06], [0.05, 0.0], [0.0, 0.0],
                                                            [0.0, 0.06], [-0.05, 0.06]]},
                   "workspace": {"home": [-0.025, -0.03]}}),
    ("concave U", {"shape": {"type": "polygon", "vertices": [[-0.06, -0.12], [0.06, -0.12], [0.06, 0.0], [0.02, 0.0],
                                                            [0.02, -0.06], [-0.02, -0.06], [-0.02, 0.0], [-0.06, 0.0]]},
                   "workspace": {"home": [-0.04, -0.09]}}),
]
NONSPECIFIC = {}
DIRECTIONAL = {"teacher": {"push": True}, "reactive": {"response": "correct"}, "cerebellum": {"directional": True}}
FEEDBACKS = [("nonspecific", NONSPECIFIC), ("directional", DIRECTIONAL)]
# The teacher leaves at 2000 of 6000 (adaptive runs, contextual layer).
GONE = [
    ("nonspecific, no layer", {"teacher": {"stop_at": 2000}}),
    ("nonspecific, layer (silence 30 s)", {"teacher": {"stop_at": 2000}, "context": {"enabled": True}}),
    ("nonspecific, layer + seen 0.5 s",
     {"teacher": {"stop_at": 2000}, "context": {"enabled": True, "absence_seen": 0.5}}),
    ("directional, no layer", dict(DIRECTIONAL, teacher={"push": True, "stop_at": 2000})),
    ("directional, layer + seen 0.5 s",
     dict(DIRECTIONAL, teacher={"push": True, "stop_at": 2000}, context={"enabled": True, "absence_seen": 0.5})),
]
# Fig. 5: taught on the circle for 325 iterations, then the square elsewhere (configs/switch.yaml), 6000 in all.
SWITCH = {"experiment": {"switch": {"at": 325, "shape": {"type": "square", "center": [0.02, 0.10], "size": 0.09},
                                    "home": [0.02, 0.10]}},
          "shape": {"type": "circle", "center": [0.0, 0.0], "size": 0.10}}


def merge(*parts):
    out = {}
    for p in parts:
        for sec, kv in p.items():
            out.setdefault(sec, {}).update(kv)
    return out


def yaml_of(cfg):
    """The config as YAML (every value in flow style: JSON is YAML)."""
    lines = []
    for sec, kv in cfg.items():
        lines.append("%s:" % sec)
        for k, v in kv.items():
            lines.append("  %s: %s" % (k, json.dumps(v)))
    return "\n".join(lines) + "\n"


def run_case(bin_dir, out_dir, tag, cfg, jobs, conditions=("reactive", "adaptive"), render=False):
    d = os.path.join(out_dir, tag)
    os.makedirs(d, exist_ok=True)
    base = {"experiment": {"iterations": ITER, "runs": RUNS, "conditions": list(conditions)},
            "render": {"size": [600, 300]}}
    path = os.path.join(d, "case.yaml")
    with open(path, "w") as f:
        f.write(yaml_of(merge(base, cfg)))
    args = [os.path.join(bin_dir, "paint_sim"), "--config", path, "--out", d, "--quiet", "--jobs", str(jobs)]
    if not render:
        args.append("--no-render")
    subprocess.run(args, check=True)
    with open(os.path.join(d, "summary.csv")) as f:
        return d, list(csv.DictReader(f))


# ---- shapes and the raster --------------------------------------------------------------------------------------

def shape_of(cfg):
    s = cfg["shape"]
    if s["type"] == "circle":
        return ("circle", np.array(s["center"]), s["size"] / 2)
    if s["type"] == "square":
        c, h = s["center"], s["size"] / 2
        v = [[c[0] - h, c[1] - h], [c[0] + h, c[1] - h], [c[0] + h, c[1] + h], [c[0] - h, c[1] + h]]
        return ("polygon", np.array(v), None)
    return ("polygon", np.array(s["vertices"]), None)


def inside(shape, x, y):
    kind, v, r = shape
    if kind == "circle":
        return (x - v[0]) ** 2 + (y - v[1]) ** 2 < r * r
    res = np.zeros(x.shape, bool)
    n = len(v)
    for i in range(n):
        (x1, y1), (x2, y2) = v[i], v[(i + 1) % n]
        cond = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        res ^= cond & (x < xc)
    return res


def distance(shape, x, y):
    kind, v, r = shape
    if kind == "circle":
        return np.abs(np.hypot(x - v[0], y - v[1]) - r)
    best = np.full(x.shape, np.inf)
    n = len(v)
    for i in range(n):
        a, b = v[i], v[(i + 1) % n]
        e = b - a
        t = np.clip(((x - a[0]) * e[0] + (y - a[1]) * e[1]) / (e @ e), 0, 1)
        best = np.minimum(best, np.hypot(x - a[0] - t * e[0], y - a[1] - t * e[1]))
    return best


class Raster:
    def __init__(self, shape):
        self.x0, self.y0 = -0.08, -0.16
        self.nx, self.ny = int(0.16 / CELL) + 1, int(0.32 / CELL) + 1
        gx = self.x0 + CELL * np.arange(self.nx)[:, None] * np.ones((1, self.ny))
        gy = self.y0 + CELL * np.arange(self.ny)[None, :] * np.ones((self.nx, 1))
        self.inside = inside(shape, gx, gy)
        self.rim = self.inside & (distance(shape, gx, gy) < 0.01)
        self.gx, self.gy = gx, gy

    def paint(self, xs, ys):
        """Cells painted by the stroke through the points (x, y), cumulative per window: coverage, spill, rim."""
        painted = np.zeros((self.nx, self.ny), bool)
        rad = STROKE / 2
        out = []
        for k in range(1, len(xs)):
            ax, ay, bx, by = xs[k - 1], ys[k - 1], xs[k], ys[k]
            i0 = max(int((min(ax, bx) - rad - self.x0) / CELL), 0)
            i1 = min(int((max(ax, bx) + rad - self.x0) / CELL) + 2, self.nx)
            j0 = max(int((min(ay, by) - rad - self.y0) / CELL), 0)
            j1 = min(int((max(ay, by) + rad - self.y0) / CELL) + 2, self.ny)
            px, py = self.gx[i0:i1, j0:j1] - ax, self.gy[i0:i1, j0:j1] - ay
            dx, dy = bx - ax, by - ay
            l2 = dx * dx + dy * dy
            t = np.clip((px * dx + py * dy) / l2, 0, 1) if l2 > 0 else 0
            painted[i0:i1, j0:j1] |= (px - t * dx) ** 2 + (py - t * dy) ** 2 <= rad * rad
            if k % WINDOW == 0 or k == len(xs) - 1:
                n = painted.sum()
                out.append((k + 1, (painted & self.inside).sum() / self.inside.sum(),
                            (painted & ~self.inside).sum() / max(n, 1), (painted & self.rim).sum() / self.rim.sum()))
        return out


def read_trace(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def windows_of(raster, rows, lo, hi):
    """Coverage of what was painted in iterations [lo, hi) alone, and the share outside there."""
    xs = np.array([float(r["x"]) for r in rows[lo:hi]])
    ys = np.array([float(r["y"]) for r in rows[lo:hi]])
    res = raster.paint(xs, ys)
    return res[-1][1], np.mean([r["inside"] == "0" for r in rows[lo:hi]])


def mean_se(v):
    v = [x for x in v if not math.isnan(x)]
    if not v:
        return float("nan"), float("nan")
    m = statistics.mean(v)
    return m, (statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else 0.0)


def fmt(ms, p=3):
    m, se = ms
    return "—" if math.isnan(m) else ("%.*f ± %.*f" % (p, m, p, se))


# ---- the corrections' direction ----------------------------------------------------------------------------------

def correction_cosines(rows, shape):
    """cos(angle) between each fresh response's movement and the inward normal at the pen, by cause."""
    out = {"grasp": [], "anticipation": []}
    for i in range(1, len(rows)):
        r = rows[i]
        if r["mode"] != "home" or (rows[i - 1]["tx"] == r["tx"] and rows[i - 1]["ty"] == r["ty"]):
            continue
        x, y = float(r["x"]), float(r["y"])
        dx, dy = float(r["tx"]) - x, float(r["ty"]) - y
        L = math.hypot(dx, dy)
        if L <= 0:
            continue
        # the inward normal numerically: the gradient of the signed distance (inside positive)
        h = 1e-4
        def sd(px, py):
            d = distance(shape, np.array([px]), np.array([py]))[0]
            return d if inside(shape, np.array([px]), np.array([py]))[0] else -d
        gx, gy = (sd(x + h, y) - sd(x - h, y)) / (2 * h), (sd(x, y + h) - sd(x, y - h)) / (2 * h)
        g = math.hypot(gx, gy)
        if g == 0:
            continue
        out.setdefault(r["cause"], []).append((dx * gx + dy * gy) / (L * g))
    return out


# ---- figures ------------------------------------------------------------------------------------------------------

COLORS = {"nonspecific reactive": "#d62728", "nonspecific adaptive": "#1f77b4",
          "directional reactive": "#ff9896", "directional adaptive": "#17becf"}


def svg_curves(curves, path, title):
    """Coverage (solid) and spill (dashed) against iterations, one panel per shape."""
    W, H, pw, ph = 1000, 560, 440, 220
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" '
           'font-size="11">' % (W, H), '<rect width="100%" height="100%" fill="white"/>',
           '<text x="10" y="16" font-size="13">%s</text>' % title]
    for si, (shape, series) in enumerate(curves.items()):
        ox, oy = 50 + (si % 2) * (pw + 60), 40 + (si // 2) * (ph + 50)
        out.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#888"/>' % (ox, oy, pw, ph))
        out.append('<text x="%d" y="%d">%s</text>' % (ox + 5, oy + 14, shape))
        for t in (0, 0.5, 1):
            out.append('<text x="%d" y="%d" text-anchor="end">%.1f</text>' % (ox - 4, oy + ph - t * ph + 4, t))
        for k in range(0, ITER + 1, 2000):
            out.append('<text x="%d" y="%d" text-anchor="middle">%d</text>' % (ox + k / ITER * pw, oy + ph + 14, k))
        for name, pts in series.items():
            for idx, dash in ((1, ""), (2, ' stroke-dasharray="4 3"')):
                p = " ".join("%.1f,%.1f" % (ox + q[0] / ITER * pw, oy + ph - q[idx] * ph) for q in pts)
                out.append('<polyline fill="none" stroke="%s" stroke-width="1.6"%s points="%s"/>' %
                           (COLORS[name], dash, p))
    ly = H - 40
    for i, name in enumerate(COLORS):
        out.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="2"/>' %
                   (50 + i * 230, ly, 75 + i * 230, ly, COLORS[name]))
        out.append('<text x="%d" y="%d">%s</text>' % (80 + i * 230, ly + 4, name))
    out.append('<text x="50" y="%d">solid: coverage (cumulative); dashed: spill (share of the paint outside, '
               'cumulative); mean of %d runs</text>' % (ly + 22, RUNS))
    out.append("</svg>")
    write_whole(path, "\n".join(out) + "\n")


def main():
    global ITER, RUNS
    bin_dir, out_dir, doc, img = sys.argv[1:5]
    if "--quick" in sys.argv:
        ITER, RUNS = 1500, 2
    jobs = int(sys.argv[sys.argv.index("--jobs") + 1]) if "--jobs" in sys.argv else os.cpu_count() or 1
    os.makedirs(os.path.join(img, "direction"), exist_ok=True)
    curves, cosines, paint_files = {}, {}, []
    results = {}
    for shape_name, shape_cfg in SHAPES:
        shape = shape_of(merge({"shape": {}}, shape_cfg))
        raster = Raster(shape)
        curves[shape_name] = {}
        for fb_name, fb_cfg in FEEDBACKS:
            tag = ("%s-%s" % (shape_name, fb_name)).replace(" ", "_")
            d, rows = run_case(bin_dir, out_dir, tag, merge(shape_cfg, fb_cfg), jobs, render=True)
            for cond in ("reactive", "adaptive"):
                R = [r for r in rows if r["condition"] == cond]
                key = (shape_name, fb_name, cond)
                per_run = {m: [float(r[m]) for r in R] for m in ("coverage", "spill", "rim_coverage", "outside_frac",
                                                                  "us_frac_last", "us_frac")}
                results[key] = {m: mean_se(v) for m, v in per_run.items()}
                series = []
                cos = {"grasp": [], "anticipation": []}
                for run in range(RUNS):
                    trace = read_trace(os.path.join(d, "trace_%s_%d.csv" % (cond, run)))
                    xs = np.array([float(r["x"]) for r in trace])
                    ys = np.array([float(r["y"]) for r in trace])
                    series.append(raster.paint(xs, ys))
                    if run < min(3, RUNS):
                        for c, v in correction_cosines(trace, shape).items():
                            cos.setdefault(c, []).extend(v)
                curves[shape_name]["%s %s" % (fb_name, cond)] = [
                    (series[0][i][0], statistics.mean(s[i][1] for s in series), statistics.mean(s[i][2] for s in series))
                    for i in range(len(series[0]))]
                cosines[key] = {c: (statistics.mean(v) if v else float("nan"), len(v)) for c, v in cos.items()}
                src = os.path.join(d, "paint_%s_0.png" % cond)
                dst = os.path.join(img, "direction", ("paint_%s.png" % "_".join(key)).replace(" ", "_"))
                if os.path.exists(src):
                    shutil.copyfile(src, dst + ".tmp")
                    os.replace(dst + ".tmp", dst)
                    paint_files.append((key, os.path.relpath(dst, os.path.dirname(doc))))
    svg_curves(curves, os.path.join(img, "direction_curves.svg"),
               "Coverage and spill over the run, %d iterations" % ITER)

    # The teacher leaves at 2000: outside and coverage per third (adaptive runs, square).
    gone = []
    for _, cfg in GONE:
        cfg["teacher"]["stop_at"] = ITER // 3
    square = shape_of(SHAPES[0][1])
    raster = Raster(square)
    for name, cfg in GONE:
        tag = "gone-" + name.replace(" ", "_").replace(",", "").replace("+", "").replace("(", "").replace(")", "")
        d, rows = run_case(bin_dir, out_dir, tag, cfg, jobs, conditions=("adaptive",))
        thirds = {t: {"cov": [], "out": [], "home": [], "reach": []} for t in range(3)}
        for run in range(RUNS):
            trace = read_trace(os.path.join(d, "trace_adaptive_%d.csv" % run))
            for t in range(3):
                lo, hi = t * ITER // 3, (t + 1) * ITER // 3
                cov, out = windows_of(raster, trace, lo, hi)
                thirds[t]["cov"].append(cov)
                thirds[t]["out"].append(out)
                thirds[t]["home"].append(sum(r["mode"] == "home" for r in trace[lo:hi]))
                xs = [float(r["x"]) for r in trace[lo:hi]]
                ys = [float(r["y"]) for r in trace[lo:hi]]
                thirds[t]["reach"].append(max(max(xs) - min(xs), max(ys) - min(ys)))
        gone.append((name, {t: {k: mean_se(v) for k, v in thirds[t].items()} for t in range(3)}))

    # Fig. 5: circle for 325 iterations, then the square elsewhere.
    d, rows = run_case(bin_dir, out_dir, "switch-directional", merge(SWITCH, DIRECTIONAL), jobs,
                       conditions=("adaptive",))
    sw_shape = shape_of({"shape": SWITCH["experiment"]["switch"]["shape"]})
    sw = {m: mean_se([float(r[m]) for r in rows]) for m in ("coverage", "spill", "rim_coverage", "us_frac_last")}
    cos_after = []
    for run in range(min(3, RUNS)):
        trace = read_trace(os.path.join(d, "trace_adaptive_%d.csv" % run))
        cos_after.extend(correction_cosines(trace[325:], sw_shape).get("anticipation", []))
    d2, rows2 = run_case(bin_dir, out_dir, "switch-nonspecific", SWITCH, jobs, conditions=("adaptive",))
    sw_n = {m: mean_se([float(r[m]) for r in rows2]) for m in ("coverage", "spill", "rim_coverage", "us_frac_last")}

    # The block of DOC_MD.
    L = []
    L.append("<!-- study-direction:begin (written by `make study-direction`; do not edit by hand) -->")
    L.append("")
    L.append("%d runs of %d iterations per condition (seeds 1-%d; a directional and a nonspecific run with the same "
             "seed share the teacher's timing draws). Mean ± standard error over runs." % (RUNS, ITER, RUNS))
    L.append("")
    L.append("| shape | feedback | condition | coverage | spill | rim_coverage | outside | US last third |")
    L.append("|---|---|---|---|---|---|---|---|")
    for (s, f, c), r in results.items():
        L.append("| %s | %s | %s | %s | %s | %s | %s | %s |" % (s, f, c, fmt(r["coverage"]), fmt(r["spill"]),
                                                               fmt(r["rim_coverage"]), fmt(r["outside_frac"]),
                                                               fmt(r["us_frac_last"])))
    L.append("")
    L.append("Direction of the responses (first 3 runs): mean cosine between the movement and the inward normal at "
             "the pen (1: straight in; a go_home scores by where home lies), and the number of responses.")
    L.append("")
    L.append("| shape | feedback | condition | grasp | anticipation |")
    L.append("|---|---|---|---|---|")
    for (s, f, c), r in cosines.items():
        L.append("| %s | %s | %s | %.2f (%d) | %.2f (%d) |" % (s, f, c, r["grasp"][0], r["grasp"][1],
                                                              r["anticipation"][0], r["anticipation"][1]))
    L.append("")
    L.append("The teacher leaves at iteration %d of %d (square, adaptive): per third, the share of iterations outside, "
             "the coverage of what that third painted alone, the iterations in a response (home or correction) and "
             "the pen's reach (largest extent, m)." % (ITER // 3, ITER))
    L.append("")
    L.append("| case | outside 1st / 2nd / 3rd | coverage 1st / 2nd / 3rd | responding 1st / 2nd / 3rd | "
             "reach 1st / 2nd / 3rd |")
    L.append("|---|---|---|---|---|")
    for name, th in gone:
        L.append("| %s | %s | %s | %s | %s |" % (
            name, " / ".join("%.3f" % th[t]["out"][0] for t in range(3)),
            " / ".join("%.3f" % th[t]["cov"][0] for t in range(3)),
            " / ".join("%.0f" % th[t]["home"][0] for t in range(3)),
            " / ".join("%.3f" % th[t]["reach"][0] for t in range(3))))
    L.append("")
    L.append("Fig. 5 switch (circle for 325 iterations, then the square elsewhere, %d iterations, adaptive): "
             "directional coverage %s, spill %s, rim %s, US last third %s; nonspecific coverage %s, spill %s, "
             "rim %s, US last third %s. After the switch the directional anticipations point inward with mean "
             "cosine %.2f (%d corrections, 3 runs)." % (
                 ITER, fmt(sw["coverage"]), fmt(sw["spill"]), fmt(sw["rim_coverage"]), fmt(sw["us_frac_last"]),
                 fmt(sw_n["coverage"]), fmt(sw_n["spill"]), fmt(sw_n["rim_coverage"]), fmt(sw_n["us_frac_last"]),
                 statistics.mean(cos_after) if cos_after else float("nan"), len(cos_after)))
    L.append("")
    L.append("![coverage and spill over the run](img/direction_curves.svg)")
    L.append("")
    L.append("Paintings, run 0 of each condition (nonspecific reactive, nonspecific adaptive, directional reactive, "
             "directional adaptive):")
    L.append("")
    for shape_name, _ in SHAPES:
        cells = [p for k, p in paint_files if k[0] == shape_name]
        L.append("%s: " % shape_name + " ".join("![%s](%s)" % (shape_name, p) for p in cells))
        L.append("")
    L.append("<!-- study-direction:end -->")
    replace_block(doc, "study-direction", L, append=True)
    print("study-direction: %s, %s" % (doc, os.path.join(img, "direction_curves.svg")))


if __name__ == "__main__":
    main()
