"""Closed-loop runs in our Box2D simulation (src/experiment), with paint_sim's trace, summary and painting."""

import numpy as np

from . import _check
from .cerebellum import _err_buf, _text
from ._native import ffi, lib
from .config import ConfigError, as_config

CONDITIONS = ("reactive", "adaptive")
MAX_ITERATIONS = 100_000_000

# The columns of paint_sim's trace_<condition>_<run>.csv (include/dacpaint/trace.h), in order.
TRACE_DTYPE = np.dtype(
    [("k", "i8"), ("x", "f8"), ("y", "f8"), ("d", "f8"), ("inside", "u1")]
    + [("cs%d" % i, "u1") for i in range(5)]
    + [("us", "f8"), ("cr", "f8"), ("h", "f8"), ("mode", "U7"), ("cause", "U12")]
    + [("tx", "f8"), ("ty", "f8"), ("q0", "f8"), ("q1", "f8"), ("q2", "f8"), ("shape", "u1")]
)

# With teacher.push: the trace CSV's columns, then the decoded direction (rad, workspace), whether it is
# confident, and the skin decoder's confidence (not in the CSV: dp_trace_row_t's dir, dir_valid, skin_conf).
TRACE_DTYPE_DIRECTION = np.dtype(TRACE_DTYPE.descr + [("dir", "f8"), ("dir_valid", "u1"), ("skin_conf", "f8")])

# The columns of paint_sim's summary.csv, from the library's one writer (protocol.h): condition, run, seed, then
# dp_metrics_t's fields, of the same names.
SUMMARY_COLUMNS = tuple(ffi.string(lib.dp_summary_column(i)).decode() for i in range(lib.DP_SUMMARY_N_COLUMNS))
_INT_METRICS = ("iterations", "us_episodes", "anticipations", "first_anticipation")


def _row_dtype():
    """dp_trace_row_t as a numpy dtype, offsets and sizes from the compiler (through cffi)."""
    def off(f):
        return ffi.offsetof("dp_trace_row_t", f)

    def integer(t):
        return "i%d" % ffi.sizeof(t)

    fields = [("k", integer("long")), ("x", "f8"), ("y", "f8"), ("d", "f8"), ("inside", integer("int")),
              ("cs", "u1"), ("us", "f8"), ("cr", "f8"), ("h", "f8"), ("mode", integer("dp_mode_t")),
              ("tx", "f8"), ("ty", "f8"), ("q", ("f8", (3,))), ("shape_index", integer("int")),
              ("dir", "f8"), ("dir_valid", integer("int")), ("skin_conf", "f8")]
    return np.dtype({"names": [f for f, _ in fields], "formats": [t for _, t in fields],
                     "offsets": [off(f) for f, _ in fields], "itemsize": ffi.sizeof("dp_trace_row_t")})


_ROW = _row_dtype()
_CAUSE_OF_MODE = np.array(["none", "grasp", "anticipation"])  # dp_mode_t: explore, home (grasp), home (CR alone)


def _trace_array(t, direction=False):
    out = np.zeros(t.n, dtype=TRACE_DTYPE_DIRECTION if direction else TRACE_DTYPE)
    if t.n == 0:
        return out
    rows = np.frombuffer(ffi.buffer(t.rows, t.n * _ROW.itemsize), dtype=_ROW)
    for f in ("k", "x", "y", "d", "inside", "us", "cr", "h", "tx", "ty"):
        out[f] = rows[f]
    for i in range(5):
        out["cs%d" % i] = (rows["cs"] >> i) & 1
    out["mode"] = np.where(rows["mode"] == lib.DP_MODE_EXPLORE, "explore", "home")
    out["cause"] = _CAUSE_OF_MODE[rows["mode"]]
    for i in range(3):
        out["q%d" % i] = rows["q"][:, i]
    out["shape"] = rows["shape_index"]
    if direction:
        for f in ("dir", "dir_valid", "skin_conf"):
            out[f] = rows[f]
    return out


class Run:
    """One finished run: ``trace`` (numpy structured array, the trace CSV's columns), ``summary``
    (dict, the summary.csv row, full precision), ``weights`` (5, replicas), ``state`` (the
    cerebellum's saved state, bytes), ``render(path)``."""

    def __init__(self, config, c_config, condition, seed, res):
        self.config = config
        self.condition = condition
        self.seed = seed
        self._c_config = c_config
        self._res = res
        m = res.metrics
        self.summary = {"condition": condition, "run": 0, "seed": seed}
        for name in SUMMARY_COLUMNS[3:]:
            v = getattr(m, name)
            self.summary[name] = int(v) if name in _INT_METRICS else float(v)
        self.trace = _trace_array(res.trace, direction=bool(c_config.push))
        n = res.n_weights
        self.weights = np.frombuffer(ffi.buffer(res.weights, n * 8), dtype=np.float64).reshape(5, n // 5).copy()
        self.state = bytes(ffi.buffer(res.saved, res.saved_len))

    @property
    def iterations(self):
        return int(self._res.trace.n)

    def render(self, path, title=None):
        """Writes the painting of this run as paint_sim draws paint_<condition>_<run>.png (PNG, written whole)."""
        p = _check.path("path", path)
        t = ffi.NULL
        if title is not None:
            if not isinstance(title, str):
                raise TypeError("title must be a str, not %s" % type(title).__name__)
            t = title.encode("utf-8")
            if b"\0" in t:
                raise ValueError("title must not contain a NUL character")
        err = _err_buf()
        if lib.pydp_render_painting(self._c_config, ffi.addressof(self._res.trace), t, p, err, len(err)) != 0:
            raise RuntimeError(_text(err))

    # The free function is bound at definition: at interpreter exit the module's globals may be gone first.
    def __del__(self, _free=lib.pydp_run_result_free):
        res = getattr(self, "_res", None)
        if res is not None:
            self._res = None
            _free(res)

    def __repr__(self):
        return "<dacpaint.Run %s seed %d, %d iterations>" % (self.condition, self.seed, self.iterations)


def run(config, condition="adaptive", seed=1, iterations=None, state=None):
    """One closed-loop run, as ``paint_sim --condition C --seed S --runs 1 [--iterations N]`` does it.

    condition: "adaptive" or "reactive"; seed: 0..2^32-1; iterations: default the config's;
    state: a saved cerebellum (``Run.state``, ``Cerebellum.save()``) to start from, as
    ``--load-weights`` (checked, and used by the adaptive condition only). Returns a Run; its trace and summary equal paint_sim's files.
    """
    cfg = as_config(config)
    if not isinstance(condition, str):
        raise TypeError("condition must be 'adaptive' or 'reactive', not %s" % type(condition).__name__)
    if condition not in CONDITIONS:
        raise ValueError("condition must be 'adaptive' or 'reactive', got %r" % condition)
    seed = _check.integer("seed", seed, 0, 2**32 - 1)
    c = cfg._copy_c()
    if iterations is not None:
        c.iterations = _check.integer("iterations", iterations, 1, MAX_ITERATIONS)
    c.seed = seed
    err = ffi.new("dp_error_t *")
    if lib.dp_config_check(c, err) != 0:
        raise ConfigError(cfg.source, 0, 0, "%s (with run()'s arguments)" % ffi.string(err.message).decode())
    buf = _err_buf()
    if not cfg._run_checked:
        # The area's reachability depends on the config alone: checked once per Config, as paint_sim does per run.
        e = ffi.new("dp_error_t *")
        if lib.dp_run_check(c, e) != 0:
            raise ConfigError(cfg.source, 0, 0, ffi.string(e.message).decode("utf-8", "replace"))
        cfg._run_checked = True
    st = ffi.NULL
    n_state = 0
    if state is not None:
        b = _check.data("state", state)
    if state is not None and condition == "adaptive":  # as paint_sim: the reactive condition has no use for it
        st, n_state = ffi.from_buffer("uint8_t[]", b), len(b)
    res = ffi.new("pydp_run_result_t *")
    if lib.pydp_run(c, 1 if condition == "adaptive" else 0, seed, st, n_state, res, buf, len(buf)) != 0:
        msg = _text(buf)
        if msg.startswith("not a saved cerebellum"):
            raise ValueError("state: " + msg)
        raise ConfigError(cfg.source, 0, 0, msg)
    return Run(cfg, c, condition, seed, res)
