"""The whole controller core (cerebellum + reactive layer, src/reactive) for use inside another simulator."""

from . import _check
from .cerebellum import _Q30, _err_buf, _text, save_of, stats_of, weights_of
from ._native import ffi, lib
from .config import ConfigError, as_config

_Q24 = float(1 << 24)
# Beyond +-2^7 m a position does not fit the core's Q24 format; far beyond any table.
_POS_LIMIT = 100.0
MODES = ("idle", "explore", "home")
CAUSES = ("none", "grasp", "anticipation")


class Controller:
    """The core of one run: what paint_sim's arm runs, for a pen moved by your own simulation.

    ``Controller(config, seed)``: the config's cerebellum, reactive layer, working area, home and
    shape (the distance d to its boundary drives the CS); ``seed`` seeds the core's exploration
    generator as a run's seed does. ``adaptive=False`` is the reactive condition (CR = 0).
    ``state`` (bytes from ``save()`` or ``Run.state``) starts from learned weights, as
    ``paint_sim --load-weights`` does. The switch of ``experiment.switch`` is not applied here:
    pass ``distance=`` to ``step`` to use a shape of your own.
    """

    def __init__(self, config, seed=1, adaptive=True, state=None):
        self._config = as_config(config)
        seed = _check.integer("seed", seed, 0, 2**32 - 1)
        adaptive = _check.boolean("adaptive", adaptive)
        self._p = ffi.new("pydp_ctrl_t *")
        self._ctrl = ffi.addressof(self._p, "ctrl")
        self._cereb = ffi.addressof(self._p.ctrl, "cereb")
        err = _err_buf()
        if lib.pydp_ctrl_init(self._p, self._config._c, seed, 1 if adaptive else 0, err, len(err)) != 0:
            raise ConfigError(self._config.source, 0, 0, _text(err))
        if state is not None:
            b = _check.data("state", state)
            st = lib.pydp_ctrl_load(self._p, ffi.from_buffer("uint8_t[]", b), len(b))
            if st != lib.DP_OK:
                raise ValueError("state: not a saved cerebellum for this config: %s"
                                 % ffi.string(lib.dp_status_message(st)).decode())
        self._xy = ffi.new("double[2]")
        self._out = ffi.new("dp_ctrl_out_t *")
        self._k = 0

    @property
    def config(self):
        return self._config

    def step(self, pen_xy, us, distance=None):
        """One control iteration (model.md §2.5 steps 3-5).

        pen_xy: the measured pen position (x, y), workspace coordinates, m. us: the teacher's
        grasp in [0, 1]. distance: the pen's distance to the shape's boundary, m (default: from
        the config's shape). Returns (target_xy or None, cr, h, mode): the target (x, y) of a
        movement issued this step (None when the current one goes on), CR and h in [0, 1], and
        the mode after the step, "idle", "explore" or "home". ``last`` has the rest.
        """
        try:
            x, y = pen_xy
        except (TypeError, ValueError):
            raise TypeError("pen_xy must be a pair (x, y) of numbers") from None
        self._xy[0] = _check.real("pen_xy[0]", x, -_POS_LIMIT, _POS_LIMIT)
        self._xy[1] = _check.real("pen_xy[1]", y, -_POS_LIMIT, _POS_LIMIT)
        u = _check.real("us", us, 0.0, 1.0)
        d = -1.0 if distance is None else _check.real("distance", distance, 0.0, _POS_LIMIT)
        lib.pydp_ctrl_step(self._p, self._xy, d, u, self._out)
        self._k += 1
        o = self._out
        target = (o.target_q24[0] / _Q24, o.target_q24[1] / _Q24) if o.new_target else None
        return target, o.cr_q30 / _Q30, o.h_q30 / _Q30, MODES[o.mode]

    @property
    def last(self):
        """The last step's whole output: target (current movement), cs mask, cr, e, h, mode, cause, new_target."""
        o = self._out
        return {
            "target": (o.target_q24[0] / _Q24, o.target_q24[1] / _Q24),
            "cs": int(o.cs),
            "cr": o.cr_q30 / _Q30,
            "e": o.e_q30 / _Q30,
            "h": o.h_q30 / _Q30,
            "mode": MODES[o.mode],
            "cause": CAUSES[o.cause],
            "new_target": int(o.new_target),
        }

    @property
    def k(self):
        return self._k

    @property
    def weights(self):
        """The cerebellum's weights, shape (5, replicas)."""
        return weights_of(self._cereb)

    @property
    def learning(self):
        return bool(self._cereb.learning)

    @learning.setter
    def learning(self, on):
        self._cereb.learning = 1 if _check.boolean("learning", on) else 0

    @property
    def stats(self):
        """The core's counters: the cerebellum's saturations and the reactive layer's movements and clips."""
        s = stats_of(self._cereb)
        r = self._ctrl.reactive.stats
        for name in ("explore_clipped", "home_clipped", "h_clamp", "go_home", "anticipations", "explorations"):
            s[name] = int(getattr(r, name))
        return s

    def save(self):
        """The cerebellum's learned state as bytes (the core's save format)."""
        return save_of(self._cereb)

    def __repr__(self):
        return "<dacpaint.Controller k=%d, %s>" % (self._k, "adaptive" if self._ctrl.adaptive else "reactive")
