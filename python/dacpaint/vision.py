"""The perception step of the core (src/vision) from Python: a camera frame (numpy) to the pen's distance and CS."""

import numpy as np

from . import _check
from ._native import ffi, lib
from .cerebellum import _err_buf, _text
from .config import ConfigError, as_config

_Q24 = float(1 << 24)


class Perception:
    """The config's head camera, calibrated from its pattern, and the core's perception (bit for bit the firmware's).

    ``Perception(config)``: the camera section of the config (``camera.*``, docs/vision.md), its calibration pattern
    drawn once and fitted, the CS thresholds of the config's cerebellum. ``step(image)`` perceives one frame, a
    (height, width) uint8 array; ``frame(pen_xy)`` draws one of the config's shape with the pen's LED at pen_xy
    (workspace coordinates, m; no arm, no paint).
    """

    def __init__(self, config):
        self._config = as_config(config)
        self._p = ffi.new("pydp_vision_t *")
        err = _err_buf()
        if lib.pydp_vision_init(self._p, self._config._c, err, len(err)) != 0:
            raise ConfigError(self._config.source, 0, 0, _text(err))
        self._out = ffi.new("dp_vision_out_t *")
        c = self._p.v.cfg
        self.shape = (int(c.height), int(c.width))

    def __del__(self):
        p = getattr(self, "_p", None)
        if p is not None:
            lib.pydp_vision_free(p)

    def step(self, image):
        """One frame: a dict of d and sd (m; sd > 0 inside), seen, cs (5 bools), pen (x, y) m, pen_px (u, v)."""
        a = _check.array("image", image, "u", "uint8 grey levels")
        if a.dtype != np.uint8 or a.shape != self.shape:
            raise ValueError("image must be a uint8 array of shape %s, got %s %s" % (self.shape, a.dtype, a.shape))
        a = np.ascontiguousarray(a)
        lib.pydp_vision_step(self._p, ffi.from_buffer("uint8_t[]", a), self._out)
        o = self._out
        return {
            "d": o.d_q24 / _Q24,
            "sd": o.sd_q24 / _Q24,
            "seen": bool(o.seen),
            "cs": [bool((o.cs >> i) & 1) for i in range(5)],
            "pen": (o.pen_q24[0] / _Q24, o.pen_q24[1] / _Q24),
            "pen_px": (o.pen_px_q8[0] / 256.0, o.pen_px_q8[1] / 256.0),
            "marker_pixels": int(o.marker_pixels),
        }

    def frame(self, pen_xy):
        """A frame of the config's table with the pen at pen_xy (x, y), m: a (height, width) uint8 array."""
        x, y = pen_xy
        img = np.zeros(self.shape, dtype=np.uint8)
        pen = ffi.new("double[2]", [_check.real("pen_xy[0]", x, -1.0, 1.0), _check.real("pen_xy[1]", y, -1.0, 1.0)])
        if lib.pydp_vision_frame(self._p, pen, ffi.from_buffer("uint8_t[]", img)) != 0:
            raise RuntimeError("the camera could not draw the frame")
        return img

    @property
    def frames(self):
        return int(self._p.v.frames)

    @property
    def unseen(self):
        return int(self._p.v.unseen)
