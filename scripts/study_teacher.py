#!/usr/bin/python3
"""The teacher study (issue #14): paint_sim over teacher models and shapes, pooled widths, a table and a plot.

Usage: study_teacher.py BIN_DIR OUT_DIR DOC_MD SVG
Runs paint_sim --no-render for every case below (niced by the caller), pools the feedback episodes
of each condition's runs, and rewrites the block between the study-teacher markers of DOC_MD and
the plot SVG (both whole or not at all: written to a temporary file, then renamed).
"""
import csv
import math
import os
import statistics
import subprocess
import sys

from study_util import write_whole, replace_block

PAPER = {"r_mean": 40.4, "r_std": 33.0, "a_mean": 14.0, "a_std": 2.6}

# The candidate models: YAML overlays on configs/default.yaml (the paper's protocol).
STEP = ""
PERSON = "teacher: {model: person, %s}"
SMOOTH = "arm: {smooth_retarget: true}\n"
GRIP = "commit: true, intensity: [0.4, 0.2], delay_off: [0.26, 0.05]"
PAPER_TEACHER = GRIP + ", insist: 3.0"
MODELS = [
    ("step", "model.md §1, today's default", STEP),
    ("commit", "commits to a seen crossing", PERSON % "commit: true"),
    ("rise", "squeeze builds up, rise 0.3 s", PERSON % "rise: 0.3"),
    ("comply", "lets go when the arm moves home (> 5 cm/s), commit", PERSON % "comply_speed: 0.05, commit: true"),
    ("grip", "grip varies g ~ N(0.4, 0.2), r_off 0.26 s, commit", PERSON % GRIP),
    ("slow-arm", "step teacher, move_time 1.0 s", "reactive: {move_time: 1.0}"),
    ("smooth", "step teacher, arm.smooth_retarget", SMOOTH.strip()),
    ("smooth+commit", "commit, smooth_retarget", SMOOTH + PERSON % "commit: true"),
    ("smooth+grip", "grip, commit, smooth_retarget (no insisting)", SMOOTH + PERSON % GRIP),
    ("smooth+grip s101", "the same, seeds 101-110", SMOOTH + PERSON % GRIP + "\nexperiment: {seed: 101}"),
    ("smooth+grip s201", "the same, seeds 201-210", SMOOTH + PERSON % GRIP + "\nexperiment: {seed: 201}"),
    ("paper", "grip, commit, insist 3 s, smooth_retarget (configs/paper.yaml)", SMOOTH + PERSON % PAPER_TEACHER),
    ("paper+rise", "paper, rise 0.3 s", SMOOTH + PERSON % (PAPER_TEACHER + ", rise: 0.3")),
    ("paper+comply", "paper, comply 5 cm/s", SMOOTH + PERSON % (PAPER_TEACHER + ", comply_speed: 0.05")),
    ("paper+slow-arm", "paper, move_time 1.0 s", SMOOTH + PERSON % PAPER_TEACHER + "\nreactive: {move_time: 1.0}"),
]
# Other shapes, homes and seeds, for the step model and the paper model (configs/paper.yaml's teacher).
SHAPES = [
    ("square, seeds 101-110", "experiment: {seed: 101}"),
    ("square, seeds 201-210", "experiment: {seed: 201}"),
    ("circle d 6 cm", "shape: {type: circle, center: [0.0, 0.0], size: 0.06}"),
    ("circle d 12 cm", "shape: {type: circle, center: [0.0, 0.0], size: 0.12}"),
    ("square, home [0.02, 0.03]", "workspace: {home: [0.02, 0.03]}"),
    ("concave L", "shape: {type: polygon, vertices: [[-0.05, -0.06], [0.05, -0.06], [0.05, 0.0], "
     "[0.0, 0.0], [0.0, 0.06], [-0.05, 0.06]]}\nworkspace: {home: [-0.025, -0.03]}"),
    ("concave U, off centre", "shape: {type: polygon, vertices: [[-0.06, -0.12], [0.06, -0.12], [0.06, 0.0], "
     "[0.02, 0.0], [0.02, -0.06], [-0.02, -0.06], [-0.02, 0.0], [-0.06, 0.0]]}\nworkspace: {home: [-0.04, -0.09]}"),
]
PAPER_MODEL = "paper"


def pooled(rows):
    n = sum(int(r["us_episodes"]) for r in rows)
    if n < 2:
        return float("nan"), float("nan"), n
    m = sum(int(r["us_episodes"]) * float(r["us_width_mean"]) for r in rows) / n
    ss = 0.0
    for r in rows:
        k, mu, sd = int(r["us_episodes"]), float(r["us_width_mean"]), float(r["us_width_std"])
        ss += max(k - 1, 0) * sd * sd + k * (mu - m) ** 2
    return m, math.sqrt(ss / (n - 1)), n


def episodes(trace, epsilon):
    """(width, CR > epsilon at the grasp) of every feedback episode of a trace."""
    out, run, cr0 = [], 0, 0.0
    with open(trace) as f:
        for row in csv.DictReader(f):
            if float(row["us"]) > 0.0:
                if run == 0:
                    cr0 = float(row["cr"])
                run += 1
            elif run:
                out.append((run, cr0 > epsilon))
                run = 0
    if run:
        out.append((run, cr0 > epsilon))
    return out


def run_case(bin_dir, out_dir, tag, overlay):
    d = os.path.join(out_dir, tag)
    os.makedirs(d, exist_ok=True)
    cfg = os.path.join(d, "case.yaml")
    with open(cfg, "w") as f:
        f.write(overlay + "\n")
    subprocess.run([os.path.join(bin_dir, "paint_sim"), "--config", cfg, "--no-render", "--quiet", "--out", d],
                   check=True)
    with open(os.path.join(d, "summary.csv")) as f:
        rows = list(csv.DictReader(f))
    R = [r for r in rows if r["condition"] == "reactive"]
    A = [r for r in rows if r["condition"] == "adaptive"]
    res = {}
    res["r_mean"], res["r_std"], res["r_n"] = pooled(R)
    res["a_mean"], res["a_std"], res["a_n"] = pooled(A)
    fr = statistics.mean(float(r["us_frac_last"]) for r in R)
    fa = statistics.mean(float(r["us_frac_last"]) for r in A)
    res["fb"] = fa / fr if fr > 0 else float("nan")
    firsts = sorted(int(r["first_anticipation"]) for r in A if int(r["first_anticipation"]) >= 0)
    res["ant"] = statistics.median(firsts) if len(firsts) == len(A) else float("inf")
    res["r_spill"] = statistics.mean(float(r["spill"]) for r in R)
    res["a_spill"] = statistics.mean(float(r["spill"]) for r in A)
    eps_cr = [e for i in range(len(A)) for e in episodes(os.path.join(d, "trace_adaptive_%d.csv" % i), 0.1)]
    with_cr = [w for w, c in eps_cr if c]
    res["a_cr_share"] = len(with_cr) / len(eps_cr) if eps_cr else float("nan")
    res["a_cr_width"] = statistics.mean(with_cr) if with_cr else float("nan")
    res["a_widths"] = [w for w, _ in eps_cr]
    res["r_widths"] = [e[0] for i in range(len(R))
                       for e in episodes(os.path.join(d, "trace_reactive_%d.csv" % i), 0.1)]
    return res


def ratio(a, b):
    return a / b if b and not math.isnan(b) else float("nan")


def fmt(v, p=1):
    return "–" if isinstance(v, float) and (math.isnan(v) or math.isinf(v)) else ("%.*f" % (p, v))


def model_row(name, what, r):
    return "| %s | %s | %s ± %s (%s) | %s ± %s (%s) | %s | %s | %s | %s | %s / %s | %s | %s |" % (
        name, what, fmt(r["r_mean"]), fmt(r["r_std"]), fmt(ratio(r["r_std"], r["r_mean"]), 2), fmt(r["a_mean"]),
        fmt(r["a_std"]), fmt(ratio(r["a_std"], r["a_mean"]), 2), fmt(ratio(r["r_mean"], r["a_mean"]), 2),
        fmt(r["fb"], 2), fmt(r["ant"], 0), "%d / %d" % (r["r_n"], r["a_n"]), fmt(r["r_spill"], 3),
        fmt(r["a_spill"], 3), fmt(r["a_cr_share"], 2), fmt(r["a_cr_width"]))


HEADER = ("| case | what | reactive width (σ/mean) | adaptive width (σ/mean) | ratio | feedback A/R | "
          "median 1st anticip. | episodes R / A | spill R / A | adaptive share CR>ε at grasp | its width |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|")


def svg_plot(results, path):
    """Reactive and adaptive pooled widths (mean ± σ) per model, with the paper's values as the first pair."""
    items = [("paper", PAPER)] + [(n, results[n]) for n, _, _ in MODELS]
    W, H, left, bottom, top = 900, 380, 60, 90, 20
    ymax = 80.0
    bw = (W - left - 20) / len(items)
    y = lambda v: top + (H - top - bottom) * (1 - min(v, ymax) / ymax)
    s = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="11">'
         % (W, H), '<rect width="100%" height="100%" fill="white"/>']
    for t in range(0, int(ymax) + 1, 20):
        s.append('<line x1="%d" x2="%d" y1="%.1f" y2="%.1f" stroke="#ddd"/>' % (left, W - 20, y(t), y(t)))
        s.append('<text x="%d" y="%.1f" text-anchor="end">%d</text>' % (left - 5, y(t) + 4, t))
    s.append('<text x="14" y="%d" transform="rotate(-90 14 %d)" text-anchor="middle">feedback width, iterations'
             ' (mean ± σ, pooled)</text>' % ((H - bottom) // 2, (H - bottom) // 2))
    for i, (name, r) in enumerate(items):
        x0 = left + i * bw + bw * 0.15
        for j, (key, colour) in enumerate((("r", "#d62728"), ("a", "#1f77b4"))):
            m, sd = r[key + "_mean"], r[key + "_std"]
            if math.isnan(m):
                continue
            x = x0 + j * bw * 0.35
            s.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="%s"/>'
                     % (x, y(m), bw * 0.3, y(0) - y(m), colour))
            s.append('<line x1="%.1f" x2="%.1f" y1="%.1f" y2="%.1f" stroke="black"/>'
                     % (x + bw * 0.15, x + bw * 0.15, y(m + sd), y(max(m - sd, 0))))
        cx = left + i * bw + bw / 2
        s.append('<text x="%.1f" y="%d" text-anchor="end" transform="rotate(-35 %.1f %d)">%s</text>'
                 % (cx, H - bottom + 14, cx, H - bottom + 14, name))
    s.append('<rect x="%d" y="%d" width="10" height="10" fill="#d62728"/><text x="%d" y="%d">reactive</text>'
             % (W - 170, top, W - 155, top + 9))
    s.append('<rect x="%d" y="%d" width="10" height="10" fill="#1f77b4"/><text x="%d" y="%d">adaptive</text>'
             % (W - 90, top, W - 75, top + 9))
    s.append("</svg>")
    write_whole(path, "\n".join(s) + "\n")


def main():
    if len(sys.argv) != 5:
        sys.exit("usage: study_teacher.py BIN_DIR OUT_DIR DOC_MD SVG")
    bin_dir, out_dir, doc, svg = sys.argv[1:]
    results = {}
    for name, what, overlay in MODELS:
        results[name] = run_case(bin_dir, out_dir, "model-" + name, overlay)
        print("study-teacher: %s done" % name, flush=True)
    paper_overlay = dict((n, o) for n, _, o in MODELS)[PAPER_MODEL]
    shapes = []
    for name, overlay in SHAPES:
        for mname, mo in (("step", STEP), (PAPER_MODEL, paper_overlay)):
            tag = "shape-%s-%s" % (mname, "".join(c if c.isalnum() else "_" for c in name))
            shapes.append((name, mname, run_case(bin_dir, out_dir, tag, (mo + "\n" + overlay).strip())))
        print("study-teacher: %s done" % name, flush=True)

    lines = ["<!-- study-teacher:begin (written by `make study-teacher`; do not edit by hand) -->", "",
             "Pooled over the 10 + 10 runs of 3000 iterations (configs/default.yaml plus the case's overlay, "
             "seeds 1-10). Paper: reactive %.1f ± %.1f (σ/mean %.2f), adaptive %.1f ± %.1f (%.2f), ratio %.2f."
             % (PAPER["r_mean"], PAPER["r_std"], PAPER["r_std"] / PAPER["r_mean"], PAPER["a_mean"],
                PAPER["a_std"], PAPER["a_std"] / PAPER["a_mean"], PAPER["r_mean"] / PAPER["a_mean"]), "",
             "### Models on the paper's square", "", HEADER]
    for name, what, _ in MODELS:
        lines.append(model_row(name, what, results[name]))
    lines += ["", "### Other shapes, homes and seeds (step model and the `%s` model)" % PAPER_MODEL, "", HEADER]
    for name, mname, r in shapes:
        lines.append(model_row(name, mname, r))
    lines += ["", "![pooled widths per model](img/study_teacher.svg)", "",
              "<!-- study-teacher:end -->"]
    svg_plot(results, svg)
    replace_block(doc, "study-teacher", lines)
    print("study-teacher: %s and %s written" % (doc, svg))


if __name__ == "__main__":
    main()
