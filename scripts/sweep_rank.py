#!/usr/bin/env python3
"""Ranks a sweep's points by their distance to target statistics (docs/sweep.md, "Ranking points").

Usage: sweep_rank.py SWEEP_CSV TARGET [TARGET ...] [--top N] [--out FILE]
  TARGET is STAT=VALUE or STAT=VALUE/SCALE, e.g. reactive.width_mean=40.4 width_ratio=2.9/0.5.
Per point and condition, the runs are pooled: the US-episode widths of every run make one sample, whose
mean and standard deviation come exactly from each run's us_episodes, us_width_mean and us_width_std
(sample std); the other columns are averaged over runs. Statistics (COND is reactive or adaptive):
  COND.width_mean, COND.width_std, COND.width_cv  pooled widths (iterations), cv = std / mean
  COND.<column>                                  mean over runs of any numeric summary.csv column
  width_ratio      reactive.width_mean / adaptive.width_mean
  feedback_ratio   adaptive.us_frac_last / reactive.us_frac_last (feedback in the runs' last third, Fig. 4)
  first_anticipation  median over the adaptive runs of first_anticipation (none when a run has none)
Distance: the sum over targets of ((stat - value) / scale)^2, scale defaulting to |value|; a point lacking
a statistic (no episodes) is placed last. Writes CSV, best first: rank, point, the swept columns, distance,
then every statistic named by a target.
"""
import csv
import math
import sys
from collections import OrderedDict

SUMMARY_FIRST = "condition"


def pooled(rows):
    """Pooled width moments of one (point, condition): (mean, sample std, episodes)."""
    n = s = s2 = 0.0
    for r in rows:
        k = float(r["us_episodes"])
        m = float(r["us_width_mean"])
        sd = float(r["us_width_std"])
        n += k
        s += k * m
        s2 += (k - 1) * sd * sd + k * m * m if k > 0 else 0.0
    if n == 0:
        return None, None, 0
    mean = s / n
    std = math.sqrt(max(0.0, (s2 - s * s / n) / (n - 1))) if n > 1 else 0.0
    return mean, std, n


def point_stats(by_cond):
    st = {}
    for cond, rows in by_cond.items():
        mean, std, _ = pooled(rows)
        st[cond + ".width_mean"] = mean
        st[cond + ".width_std"] = std
        st[cond + ".width_cv"] = std / mean if mean else None
        for col in rows[0]:
            try:
                vals = [float(r[col]) for r in rows]
            except (TypeError, ValueError):
                continue
            st.setdefault(cond + "." + col, sum(vals) / len(vals))
    rm, am = st.get("reactive.width_mean"), st.get("adaptive.width_mean")
    st["width_ratio"] = rm / am if rm and am else None
    ru, au = st.get("reactive.us_frac_last"), st.get("adaptive.us_frac_last")
    st["feedback_ratio"] = au / ru if ru and au is not None else None
    firsts = sorted(int(float(r["first_anticipation"])) for r in by_cond.get("adaptive", []))
    ok = firsts and firsts[0] >= 0
    st["first_anticipation"] = (firsts[len(firsts) // 2] if len(firsts) % 2 else
                                (firsts[len(firsts) // 2 - 1] + firsts[len(firsts) // 2]) / 2) if ok else None
    return st


def parse_target(t):
    name, _, v = t.partition("=")
    if not name or not v:
        sys.exit("sweep_rank: a target is STAT=VALUE or STAT=VALUE/SCALE, not '%s'" % t)
    value, _, scale = v.partition("/")
    value = float(value)
    scale = float(scale) if scale else abs(value) or 1.0
    return name, value, scale


def main(argv):
    args, top, out = [], None, None
    i = 1
    while i < len(argv):
        if argv[i] == "--top":
            top = int(argv[i + 1])
            i += 2
        elif argv[i] == "--out":
            out = argv[i + 1]
            i += 2
        else:
            args.append(argv[i])
            i += 1
    if len(args) < 2:
        sys.exit(__doc__)
    targets = [parse_target(t) for t in args[1:]]
    points = OrderedDict()
    with open(args[0], newline="") as f:
        rd = csv.DictReader(f)
        swept = rd.fieldnames[1 : rd.fieldnames.index(SUMMARY_FIRST)]
        for r in rd:
            p = points.setdefault(int(r["point"]), {"swept": [r[k] for k in swept], "cond": OrderedDict()})
            p["cond"].setdefault(r["condition"], []).append(r)
    ranked = []
    for pid, p in points.items():
        st = point_stats(p["cond"])
        for name, _, _ in targets:
            if name not in st and not any(k.startswith(name.split(".")[0] + ".") for k in st):
                sys.exit("sweep_rank: unknown statistic '%s'" % name)
        d = 0.0
        for name, value, scale in targets:
            x = st.get(name)
            d = math.inf if x is None else d + ((x - value) / scale) ** 2
        ranked.append((d, pid, p["swept"], [st.get(n) for n, _, _ in targets]))
    ranked.sort(key=lambda e: (e[0], e[1]))
    fh = open(out, "w", newline="") if out else sys.stdout
    w = csv.writer(fh, lineterminator="\n")
    w.writerow(["rank", "point"] + swept + ["distance"] + [n for n, _, _ in targets])
    for k, (d, pid, sw, vals) in enumerate(ranked[:top] if top else ranked):
        w.writerow([k + 1, pid] + sw + ["%.6g" % d] + ["" if v is None else "%.6g" % v for v in vals])
    if out:
        fh.close()


if __name__ == "__main__":
    main(sys.argv)
