"""run() against paint_sim: the same trace, summary and saved cerebellum for the same config and seed; its refusals."""

import csv
import os

import numpy as np
import pytest

import dacpaint
from conftest import config_path, program

CASES = [("default.yaml", 600, "adaptive", 1), ("default.yaml", 600, "adaptive", 7), ("default.yaml", 600, "reactive", 7),
         ("switch.yaml", 500, "adaptive", 2), ("switch.yaml", 500, "adaptive", 11)]


def paint_sim(cfg_name, iterations, condition, seed, out, *extra):
    rc, _, err = program("paint_sim", "--config", config_path(cfg_name), "--runs", "1", "--iterations", str(iterations),
                         "--condition", condition, "--seed", str(seed), "--no-render", "--quiet", "--out", out, *extra)
    assert rc == 0, err


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_trace_equal(trace, path):
    header, rows = read_csv(path)
    assert tuple(header) == trace.dtype.names
    assert len(rows) == len(trace)
    for j, name in enumerate(header):
        col = [r[j] for r in rows]
        if trace.dtype[name].kind == "U":
            assert col == list(trace[name]), name
        else:
            # the CSV's numbers read back to the same doubles: equality, not closeness
            want = np.array([float(x) for x in col])
            assert np.array_equal(want, trace[name].astype(np.float64)), name


def summary_text(s):
    return [str(s[c]) if isinstance(s[c], (int, str)) else "%.6f" % s[c] for c in dacpaint.SUMMARY_COLUMNS]


@pytest.mark.parametrize("cfg_name, iterations, condition, seed", CASES)
def test_run_equals_paint_sim(cfg_name, iterations, condition, seed, workdir):
    saved = os.path.join(workdir, "w.bin")
    extra = ("--save-weights", saved) if condition == "adaptive" else ()
    paint_sim(cfg_name, iterations, condition, seed, workdir, *extra)
    r = dacpaint.run(dacpaint.load_config(config_path(cfg_name)), condition, seed=seed, iterations=iterations)
    assert r.iterations == iterations and r.trace.dtype == dacpaint.TRACE_DTYPE
    assert_trace_equal(r.trace, os.path.join(workdir, "trace_%s_0.csv" % condition))
    header, rows = read_csv(os.path.join(workdir, "summary.csv"))
    assert tuple(header) == dacpaint.SUMMARY_COLUMNS and len(rows) == 1
    assert summary_text(r.summary) == rows[0]
    if condition == "adaptive":
        with open(saved, "rb") as f:
            assert f.read() == r.state
        assert r.trace["cr"].max() > 0 and np.abs(r.weights).max() > 0
    else:
        assert not r.trace["cr"].any()
    if cfg_name == "switch.yaml":
        assert set(r.trace["shape"]) == {0, 1}


def test_state_continues_like_load_weights(workdir):
    cfg = dacpaint.default_config()
    first = dacpaint.run(cfg, "adaptive", seed=4, iterations=400)
    path = os.path.join(workdir, "w.bin")
    with open(path, "wb") as f:
        f.write(first.state)
    out = os.path.join(workdir, "o")
    paint_sim("default.yaml", 300, "adaptive", 5, out, "--load-weights", path)
    second = dacpaint.run(cfg, "adaptive", seed=5, iterations=300, state=first.state)
    assert_trace_equal(second.trace, os.path.join(out, "trace_adaptive_0.csv"))
    assert second.trace["cr"][0] == 0 and second.trace["cr"].max() > 0  # trained weights, filters from zero


def test_deterministic_and_iterations_default():
    cfg = dacpaint.default_config({"experiment.iterations": 200})
    a, b = dacpaint.run(cfg, seed=9), dacpaint.run(cfg, seed=9)
    assert a.iterations == 200 and a.summary == b.summary and np.array_equal(a.trace, b.trace)
    assert a.condition == "adaptive" and a.seed == 9


def test_render(workdir):
    r = dacpaint.run(dacpaint.default_config(), "adaptive", seed=1, iterations=300)
    png = os.path.join(workdir, "p.png")
    r.render(png)
    r.render(os.path.join(workdir, "t.png"), title="k_noi 0.3")
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(RuntimeError) as ei:
        r.render(os.path.join(workdir, "no", "such", "folder.png"))
    assert "folder.png" in str(ei.value)
    assert sorted(os.listdir(workdir)) == ["p.png", "t.png"]  # nothing half-written left behind
    for bad, exc in ((None, TypeError), (3, TypeError), ("", ValueError), ("a\0b.png", ValueError)):
        with pytest.raises(exc):
            r.render(bad)
    with pytest.raises(TypeError):
        r.render(png, title=5)


@pytest.mark.parametrize("kwargs, exc", [
    ({"condition": "both"}, ValueError), ({"condition": 1}, TypeError), ({"condition": None}, TypeError),
    ({"seed": -1}, ValueError), ({"seed": 2**32}, ValueError), ({"seed": 1.5}, TypeError), ({"seed": "1"}, TypeError),
    ({"iterations": 0}, ValueError), ({"iterations": 10**9}, ValueError), ({"iterations": 2.0}, TypeError),
    ({"state": "abc"}, TypeError), ({"state": b"garbage"}, ValueError), ({"state": 5}, TypeError),
])
def test_run_bad_arguments(kwargs, exc):
    with pytest.raises(exc):
        dacpaint.run(dacpaint.default_config(), **{"iterations": 50, **kwargs})


def test_run_config_refusals(workdir):
    with pytest.raises(TypeError):
        dacpaint.run({"experiment": {}})
    # the switch at 325 lies beyond 100 iterations
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.run(dacpaint.load_config(config_path("switch.yaml")), iterations=100)
    assert ei.value.file.endswith("switch.yaml") and "run()" in ei.value.message
    # a working area the arm cannot reach: refused with paint_sim's line
    path = os.path.join(workdir, "far.yaml")
    with open(path, "w") as f:
        f.write("workspace:\n  origin: [0.5, 0.0]\n")
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.run(dacpaint.load_config(path), iterations=10)
    rc, _, err = program("paint_sim", "--config", path, "--out", os.path.join(workdir, "o"))
    assert rc == 2 and err.strip() == "paint_sim: " + str(ei.value) and "reach" in ei.value.message


def test_directional_keys_and_trace():
    """Issue #23's keys through load_config; the decoded direction in the trace of a run with teacher.push."""
    cfg = dacpaint.load_config(config_path("default.yaml"), {"teacher.push": True, "teacher.push_error": 10.0,
                                                        "reactive.response": "correct",
                                                        "cerebellum.directional": True, "skin.noise": 2.0})
    r = dacpaint.run(cfg, "adaptive", seed=3, iterations=1500)
    assert r.trace.dtype == dacpaint.TRACE_DTYPE_DIRECTION
    t = r.trace
    grasp = t["us"] > 0
    assert grasp.any() and (t["skin_conf"][grasp] > 0.3).all()
    assert t["dir_valid"].sum() > 0 and ((t["dir"] >= 0) & (t["dir"] < 2 * np.pi)).all()
    assert "rim_coverage" in r.summary and 0 <= r.summary["rim_coverage"] <= 1
    with pytest.raises(dacpaint.ConfigError):
        dacpaint.load_config(config_path("default.yaml"), {"reactive.response": "sideways"})
