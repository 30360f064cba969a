"""load_config, overrides, to_dict and ConfigError: the programs' FILE:LINE:COLUMN, every refusal path."""

import math
import os

import numpy as np
import pytest

import dacpaint
from conftest import config_path, program


def write(workdir, name, text):
    p = os.path.join(workdir, name)
    with open(p, "w") as f:
        f.write(text)
    return p


def test_default_equals_default_yaml():
    assert dacpaint.load_config(config_path("default.yaml")) == dacpaint.default_config()
    d = dacpaint.default_config().to_dict()
    assert d["experiment"]["iterations"] == 3000 and d["cerebellum"]["k_noi"] == 0.3
    assert d["shape"] == {"type": "square", "center": [0, 0], "size": 0.1}


@pytest.mark.parametrize("name", ["default.yaml", "concave.yaml", "switch.yaml", "extinction.yaml"])
def test_to_dict_round_trip(name):
    cfg = dacpaint.load_config(config_path(name))
    again = dacpaint.default_config(overrides=cfg.to_dict())
    assert again == cfg and again.to_yaml() == cfg.to_yaml()


def test_to_yaml_is_paint_sims_config_yaml(workdir):
    cfg = dacpaint.load_config(config_path("switch.yaml"), {"experiment.runs": 1, "experiment.iterations": 400})
    rc, _, err = program("paint_sim", "--config", config_path("switch.yaml"), "--runs", "1", "--iterations", "400",
                         "--no-render", "--quiet", "--out", workdir)
    assert rc == 0, err
    with open(os.path.join(workdir, "config.yaml")) as f:
        assert f.read() == cfg.to_yaml()


def test_overrides():
    cfg = dacpaint.load_config(config_path("default.yaml"), {"cerebellum.k_noi": 0.5, "experiment.iterations": 1500,
                                                             "shape": {"type": "circle", "size": 0.08}})
    d = cfg.to_dict()
    assert d["cerebellum"]["k_noi"] == 0.5 and d["experiment"]["iterations"] == 1500
    assert d["shape"] == {"type": "circle", "center": [0, 0], "size": 0.08}
    # numpy scalars and arrays are values too; with_overrides leaves the original alone
    c2 = cfg.with_overrides({"cerebellum.eta": np.float64(0.01), "workspace.home": np.array([0.01, 0.0])})
    assert c2.to_dict()["cerebellum"]["eta"] == 0.01 and c2.to_dict()["workspace"]["home"] == [0.01, 0]
    assert cfg.to_dict()["cerebellum"]["eta"] == 0.002
    # replicas alone re-spreads the default time constants, as in a file
    c3 = dacpaint.default_config({"cerebellum.replicas": 4})
    assert len(c3.to_dict()["cerebellum"]["tau_decay"]) == 4
    assert dacpaint.default_config({}) == dacpaint.default_config()


def test_file_errors_have_file_line_column(workdir):
    bad = write(workdir, "bad.yaml", "experiment:\n  iterations: 10\ncerebellum:\n  k_noi: 5\n")
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.load_config(bad)
    e = ei.value
    assert (e.file, e.line, e.column) == (bad, 4, 10)
    assert str(e) == "%s:%d:%d: %s" % (bad, e.line, e.column, e.message) and "k_noi" in e.message
    # the same line paint_sim prints
    rc, _, err = program("paint_sim", "--config", bad, "--out", os.path.join(workdir, "o"))
    assert rc == 2 and err.strip() == "paint_sim: " + str(e)
    assert isinstance(e, ValueError)


def test_file_errors_more(workdir):
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.load_config(os.path.join(workdir, "missing.yaml"))
    assert ei.value.file.endswith("missing.yaml") and "cannot open" in ei.value.message
    syntax = write(workdir, "syntax.yaml", "experiment:\n  iterations: [1, 2\n")
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.load_config(syntax)
    assert ei.value.line >= 2
    unknown = write(workdir, "unknown.yaml", "cerebellum:\n  k_nio: 0.3\n")
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.load_config(unknown)
    assert (ei.value.line, ei.value.column) == (2, 3) and "k_nio" in str(ei.value)


@pytest.mark.parametrize("bad", [None, 3, b"x.yaml", ["a"]])
def test_path_type(bad):
    with pytest.raises(TypeError):
        dacpaint.load_config(bad)


@pytest.mark.parametrize("bad", ["", "con\0fig.yaml"])
def test_path_value(bad):
    with pytest.raises(ValueError):
        dacpaint.load_config(bad)


@pytest.mark.parametrize("over, key, words", [
    ({"cerebellum.k_noi": 5}, "cerebellum.k_noi", "k_noi"),
    ({"cerebellum.k_noi": math.nan}, "cerebellum.k_noi", "k_noi"),
    ({"cerebellum.k_noi": "high"}, "cerebellum.k_noi", "k_noi"),
    ({"cerebellum.k_nio": 0.3}, "cerebellum.k_nio", "k_nio"),
    ({"nosection.x": 1}, "nosection.x", "nosection"),
    ({"experiment.iterations": 2.5}, "experiment.iterations", "iterations"),
    ({"cerebellum.eta": 0.1, "teacher.stop_at": 5000}, "teacher.stop_at", "stop_at"),
    ({"shape": {"type": "hexagon"}}, "shape", "hexagon"),
    ({"cerebellum.thresholds": [0.1, 0.2]}, "cerebellum.thresholds", "thresholds"),
])
def test_override_errors(over, key, words):
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.default_config(over)
    e = ei.value
    assert e.file == "override " + key and (e.line, e.column) == (0, 0)
    assert words in e.message and str(e) == "override %s: %s" % (key, e.message)


@pytest.mark.parametrize("over", [{"cerebellum..k_noi": 1}, {"cerebellum.k-noi": 1}, {"": 1}, {"a\0b": 1},
                                  {"cerebellum.eta": 0.1, "shape": {"bad key": 1}}])
def test_override_keys_refused(over):
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.default_config(over)
    assert ei.value.file.startswith("override ")
    assert "eta" not in ei.value.file  # the refused override is named, not the first one


def test_overrides_apply_in_order():
    # each override is a map on top of what is set (paint_sweep's dp_config_override)
    c = dacpaint.default_config({"shape": {"type": "circle", "size": 0.08}, "shape.size": 0.05})
    assert c.to_dict()["shape"] == {"type": "circle", "center": [0, 0], "size": 0.05}
    c = dacpaint.default_config({"cerebellum": {"k_noi": 0.1}, "cerebellum.eta": 0.1})
    assert (c.to_dict()["cerebellum"]["k_noi"], c.to_dict()["cerebellum"]["eta"]) == (0.1, 0.1)


@pytest.mark.parametrize("over", [["cerebellum.k_noi", 0.5], "cerebellum.k_noi=0.5", {1: 0.5},
                                  {"cerebellum.k_noi": object()}, {"cerebellum.k_noi": {0.5}}])
def test_override_types_refused(over):
    with pytest.raises(TypeError):
        dacpaint.default_config(over)


def test_cross_field_clash_names_the_source():
    # iterations below the file's stop_at: the clash is reported against the key given in the overrides
    with pytest.raises(dacpaint.ConfigError) as ei:
        dacpaint.load_config(config_path("extinction.yaml"), {"experiment.iterations": 1000})
    assert "stop_at" in ei.value.message or "iterations" in ei.value.message


def test_config_is_not_constructible():
    with pytest.raises(TypeError):
        dacpaint.Config()
