"""The fixed-point cerebellum (src/cereb) from Python: the same integer arithmetic as cereb_replay and the firmware."""

import numpy as np

from . import _check
from ._native import ffi, lib
from .config import ConfigError, as_config

N_CS = lib.DP_CEREB_N_CS
_Q30 = float(1 << 30)
_BITS = np.array([1 << i for i in range(N_CS)], dtype=np.uint8)


def _err_buf():
    return ffi.new("char[]", lib.PYDP_ERR_LEN)


def _text(buf):
    return ffi.string(buf).decode("utf-8", "replace")


def cs_mask(name, cs):
    """One CS input as the core's 5-bit mask: an int 0..31, or 5 booleans (or 0/1) for cs0..cs4."""
    if isinstance(cs, (bool, np.bool_)):
        raise TypeError("%s must be an int 0..31 or 5 booleans, not a single bool" % name)
    if isinstance(cs, (int, np.integer)):
        return _check.integer(name, cs, 0, (1 << N_CS) - 1)
    a = _check.array(name, cs, "biu", "booleans or 0/1 integers")
    if a.shape != (N_CS,):
        raise ValueError("%s must be an int 0..31 or %d booleans, got shape %s" % (name, N_CS, a.shape))
    if np.any((a != 0) & (a != 1)):
        raise ValueError("%s: each cs_i must be 0 or 1" % name)
    return int(a.astype(np.uint8) @ _BITS)


def cs_masks(name, cs):
    """N CS inputs as uint8 masks: shape (N, 5) of booleans (or 0/1), or shape (N,) of ints 0..31."""
    a = _check.array(name, cs, "biu", "booleans or integers")
    if a.ndim == 2 and a.shape[1] == N_CS:
        if a.dtype.kind != "b" and a.size and np.any((a != 0) & (a != 1)):
            raise ValueError("%s: each cs_i must be 0 or 1" % name)
        rows = np.ascontiguousarray(a.view(np.uint8) if a.dtype.kind == "b" else a, dtype=np.uint8)
        masks = np.empty(a.shape[0], dtype=np.uint8)
        if masks.size:
            lib.pydp_cs_pack(ffi.from_buffer("uint8_t[]", rows), masks.size,
                             ffi.from_buffer("uint8_t[]", masks, require_writable=True))
        return masks
    if a.ndim == 1:
        if a.size and (a.min() < 0 or a.max() > (1 << N_CS) - 1):
            raise ValueError("%s: masks must be in 0..31" % name)
        return np.ascontiguousarray(a, dtype=np.uint8)
    raise ValueError("%s must have shape (N, %d) (or (N,) of 5-bit masks), got %s" % (name, N_CS, a.shape))


def unit_array(name, us, n=None):
    """N values in [0, 1] as a contiguous float64 array; no NaN."""
    a = _check.array(name, us, "biuf", "numbers")
    if a.ndim != 1:
        raise ValueError("%s must have shape (N,), got %s" % (name, a.shape))
    if n is not None and a.shape[0] != n:
        raise ValueError("%s has %d values but cs has %d rows" % (name, a.shape[0], n))
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.size:
        if not np.all(np.isfinite(a)):
            raise ValueError("%s: values must be finite (index %d is not)" % (name, int(np.argmin(np.isfinite(a)))))
        if a.min() < 0.0 or a.max() > 1.0:
            bad = int(np.argmax((a < 0.0) | (a > 1.0)))
            raise ValueError("%s: values must be in [0, 1], %r at index %d" % (name, float(a[bad]), bad))
    return a


def weights_of(cereb_ptr):
    """The weights of a C cerebellum as a (5, n) float64 array, row i for CS i, column j for replica j."""
    w = np.empty(lib.DP_CEREB_MAX_BASES, dtype=np.float64)
    n = lib.pydp_weights(cereb_ptr, ffi.from_buffer("double[]", w, require_writable=True), w.size)
    return w[:n].reshape(N_CS, n // N_CS).copy()


def save_of(cereb_ptr):
    n = lib.dp_cereb_save_size(cereb_ptr)
    buf = ffi.new("uint8_t[]", n)
    if lib.dp_cereb_save(cereb_ptr, buf, n) != n:
        raise RuntimeError("the cerebellum could not be saved")
    return bytes(ffi.buffer(buf, n))


def stats_of(cereb_ptr):
    s = cereb_ptr.stats
    return {"w_sat": s.w_sat, "cr_low": s.cr_low, "cr_high": s.cr_high, "us_clamp": s.us_clamp}


class Cerebellum:
    """The cerebellum of a config (its ``cerebellum`` section and ``experiment.period``), in fixed point.

    Results are bit for bit those of ``cereb_replay --config FILE`` on the same rows: CR and e
    are returned as doubles holding the Q30 values exactly (``round(cr * 2**30)`` is the core's
    integer).
    """

    def __init__(self, config):
        self._config = as_config(config)
        self._p = ffi.new("pydp_cereb_t *")
        self._c = ffi.addressof(self._p, "c")
        err = _err_buf()
        if lib.pydp_cereb_init(self._p, self._config._c, err, len(err)) != lib.DP_OK:
            raise ConfigError(self._config.source, 0, 0, _text(err))
        self._out = ffi.new("dp_cereb_out_t *")

    @property
    def config(self):
        return self._config

    def step(self, cs, us):
        """One iteration: cs an int 0..31 (bit i = cs_i) or 5 booleans, us in [0, 1]. Returns (cr, e)."""
        mask = cs_mask("cs", cs)
        u = _check.real("us", us, 0.0, 1.0)
        lib.dp_cereb_step(self._c, mask, lib.dp_q30_from_double_sat(u), self._out)
        return self._out.cr_q30 / _Q30, self._out.e_q30 / _Q30

    def replay(self, cs, us):
        """N iterations in one C loop: cs shape (N, 5) (or (N,) masks), us shape (N,). Returns (cr, e) arrays."""
        masks = cs_masks("cs", cs)
        u = unit_array("us", us, masks.shape[0])
        n = masks.shape[0]
        cr = np.empty(n, dtype=np.float64)
        e = np.empty(n, dtype=np.float64)
        if n:
            lib.pydp_cereb_replay(
                self._p,
                ffi.from_buffer("uint8_t[]", masks),
                ffi.from_buffer("double[]", u),
                n,
                ffi.from_buffer("double[]", cr, require_writable=True),
                ffi.from_buffer("double[]", e, require_writable=True),
            )
        return cr, e

    @property
    def weights(self):
        """The weights, float64 array of shape (5, replicas): row i for threshold i, column j for replica j."""
        return weights_of(self._c)

    @property
    def stats(self):
        """Saturation counters: w_sat, cr_low, cr_high, us_clamp (see include/dacpaint/cereb.h)."""
        return stats_of(self._c)

    @property
    def k(self):
        """Iterations stepped since the start (or the last reset)."""
        return int(self._c.k)

    @property
    def learning(self):
        """True: the weights are updated each step (the default); False: frozen."""
        return bool(self._c.learning)

    @learning.setter
    def learning(self, on):
        self._c.learning = 1 if _check.boolean("learning", on) else 0

    def reset(self, keep_weights=False):
        """Zeroes filters, history, k and stats; the weights too unless keep_weights."""
        lib.dp_cereb_reset(self._c, 1 if _check.boolean("keep_weights", keep_weights) else 0)

    def save(self):
        """The learned state in the core's save format (docs/model.md, "Saved state") as bytes."""
        return save_of(self._c)

    @classmethod
    def load(cls, config, data):
        """A cerebellum of config that continues exactly where the saved one stopped.

        ValueError when data is not a saved state of this config (format, checksum, version,
        another cerebellum config).
        """
        c = cls(config)
        b = _check.data("data", data)
        st = lib.dp_cereb_load(c._c, ffi.from_buffer("uint8_t[]", b), len(b))
        if st != lib.DP_OK:
            raise ValueError("not a saved cerebellum for this config: %s" % ffi.string(lib.dp_status_message(st)).decode())
        return c

    def __repr__(self):
        return "<dacpaint.Cerebellum k=%d, %d replicas, learning %s>" % (
            self.k, self._c.cfg.n_replicas, "on" if self.learning else "off")
