"""Experiment configurations: loaded and checked by the C loader (src/config), overridden by dotted keys."""

import json
import math
import numbers
import re
from collections.abc import Mapping

import numpy as np

from . import _check
from ._native import ffi, lib

DEFAULT_SOURCE = "(built-in default)"


class ConfigError(ValueError):
    """A configuration the loader or a check refused.

    ``str(e)`` is the programs' one line, in the form of the library's ``dp_error_format``:
    ``FILE:LINE:COLUMN: message`` where the place is known, ``FILE: message`` where it is not
    (never a made-up ``:0:0``); ``file``, ``line`` and ``column`` (1-based, 0 when unknown) say
    where. For a bad override, ``file`` is ``override KEY`` (the dotted key given) and line and
    column are 0.
    """

    def __init__(self, file, line, column, message):
        super().__init__(file, line, column, message)
        self.file = file
        self.line = line
        self.column = column
        self.message = message

    def __str__(self):
        # The forms of dp_error_format (src/util/error.c), so Python and the programs print alike.
        if self.file and self.line and self.column:
            return "%s:%d:%d: %s" % (self.file, self.line, self.column, self.message)
        if self.file and self.line:
            return "%s:%d: %s" % (self.file, self.line, self.message)
        if self.file:
            return "%s: %s" % (self.file, self.message)
        if self.line:
            return "line %d: %s" % (self.line, self.message)
        return self.message


def _error_from_c(err, file=None):
    return ConfigError(
        file if file is not None else ffi.string(err.file).decode("utf-8", "replace"),
        int(err.line),
        int(err.column),
        ffi.string(err.message).decode("utf-8", "replace"),
    )


class Config:
    """One checked experiment configuration (every section of configs/default.yaml).

    Immutable: ``with_overrides`` gives a new one. ``source`` names where it came from (a file
    name, or ``(built-in default)``), as error messages do.
    """

    __slots__ = ("_c", "source", "_run_checked")

    def __init__(self, *args, **kwargs):
        raise TypeError("use dacpaint.load_config() or dacpaint.default_config()")

    @classmethod
    def _wrap(cls, c, source):
        self = object.__new__(cls)
        self._c = c
        self.source = source
        self._run_checked = False
        return self

    def _copy_c(self):
        c = ffi.new("dp_config_t *")
        c[0] = self._c[0]
        return c

    def with_overrides(self, overrides):
        """A new Config: this one with ``overrides`` (a dict of dotted keys, see load_config) applied."""
        c = self._copy_c()
        _apply_overrides(c, overrides, self.source)
        return Config._wrap(c, self.source)

    def to_yaml(self):
        """The effective configuration as YAML, every key, as paint_sim writes config.yaml."""
        text = ffi.new("char **")
        n = ffi.new("size_t *")
        if lib.pydp_config_yaml(self._c, text, n) != 0:
            raise ValueError("%s: the configuration cannot be written (a value is not finite)" % self.source)
        try:
            return ffi.unpack(text[0], n[0]).decode("utf-8")
        finally:
            lib.pydp_free(text[0])

    def to_dict(self):
        """The effective configuration as nested dicts: {section: {key: value}}, the keys of the YAML files.

        Lists are Python lists, numbers int or float as written (a double equal to a whole number
        reads as an int), true/false bool, names str. ``default_config(overrides=c.to_dict())`` equals ``c``.
        """
        return _parse_written(self.to_yaml())

    def __eq__(self, other):
        return isinstance(other, Config) and self.to_yaml() == other.to_yaml()

    def __hash__(self):
        return hash(self.to_yaml())

    def __repr__(self):
        return "<dacpaint.Config from %s>" % self.source


def default_config(overrides=None):
    """The built-in default configuration (the values of configs/default.yaml), with optional overrides."""
    c = ffi.new("dp_config_t *")
    lib.dp_config_default(c)
    if overrides is not None:
        _apply_overrides(c, overrides, DEFAULT_SOURCE)
    return Config._wrap(c, DEFAULT_SOURCE)


def load_config(path, overrides=None):
    """Loads a YAML config file on top of the defaults, then applies ``overrides``.

    ``overrides``: a dict of dotted keys to values, e.g. ``{"cerebellum.k_noi": 0.5,
    "experiment.iterations": 1500, "shape": {"type": "circle", "size": 0.08}}``; a key names a
    section or a key inside one, a value is what the YAML file would hold there (numbers, lists,
    names, dicts). All overrides are loaded as one document, then the whole config is checked.
    Raises ConfigError (FILE:LINE:COLUMN) for a bad file or override.
    """
    p = _check.path("path", path)
    c = ffi.new("dp_config_t *")
    lib.dp_config_default(c)
    err = ffi.new("dp_error_t *")
    if lib.dp_config_load_file(c, p, err) != 0:
        raise _error_from_c(err)
    source = p.decode("utf-8", "replace")
    if overrides is not None:
        _apply_overrides(c, overrides, source)
    return Config._wrap(c, source)


def as_config(config):
    if not isinstance(config, Config):
        raise TypeError("config must be a dacpaint.Config (load_config, default_config), not %s" % type(config).__name__)
    return config


# ---- overrides: dotted keys -> dp_config_override (src/config/config_override.c) ----

_KEY_PART = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _flow(key, v):
    """v as a YAML flow value (JSON-like); non-finite numbers as YAML's .nan/.inf, which the loader refuses."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        f = float(v)
        if math.isnan(f):
            return ".nan"
        if math.isinf(f):
            return ".inf" if f > 0 else "-.inf"
        return repr(f)
    if isinstance(v, str):
        return json.dumps(v)
    if v is None:
        return "~"
    if isinstance(v, Mapping):
        items = []
        for k, x in v.items():
            if not isinstance(k, str) or not _KEY_PART.match(k):
                raise ConfigError("override %s" % key, 0, 0, "%r is not a config key" % (k,))
            items.append("%s: %s" % (k, _flow(key, x)))
        return "{" + ", ".join(items) + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_flow(key, x) for x in v) + "]"
    raise TypeError("override %s: a %s is not a config value" % (key, type(v).__name__))


def _apply_overrides(c, overrides, source):
    """Applies overrides in order with the config module's dp_config_override, then its whole-config check.

    Override i is given as if written on line i + 1 of a file, so that the line of a refusal (a
    bad key, a bad value, or a cross-field check pointing at a key) tells which override it was.
    """
    if not isinstance(overrides, Mapping):
        raise TypeError("overrides must be a dict of dotted keys, not %s" % type(overrides).__name__)
    keys, texts = [], []
    for key, value in overrides.items():
        if not isinstance(key, str):
            raise TypeError("override keys must be str, not %s" % type(key).__name__)
        k = key.encode("utf-8")
        if b"\0" in k:
            raise ConfigError("override %s" % key.replace("\0", "\\0"), 0, 0, "a key must not contain a NUL character")
        text = _flow(key, value).encode("utf-8")
        keys.append((key, k))
        texts.append(text)
    if not keys:
        return
    ov = ffi.new("dp_config_override_t[]", len(keys))
    keep = []
    for i, ((_, k), text) in enumerate(zip(keys, texts)):
        kc, vc = ffi.new("char[]", k), ffi.new("char[]", text)
        keep += [kc, vc]
        ov[i].key, ov[i].value, ov[i].len = kc, vc, len(text)
        ov[i].line = ov[i].key_line = i + 1
        ov[i].column = ov[i].key_column = 1
    err = ffi.new("dp_error_t *")
    if lib.dp_config_override(c, ov, len(keys), b"overrides", err) != 0:
        line = int(err.line)
        msg = ffi.string(err.message).decode("utf-8", "replace")
        if 1 <= line <= len(keys):
            raise ConfigError("override %s" % keys[line - 1][0], 0, 0, msg)
        raise ConfigError(source, 0, 0, msg + " (with the overrides)")


# ---- to_dict: the YAML dp_config_write writes (block maps, block lists, flow lists of scalars) ----

_COMMENT = re.compile(r"(^|\s)#.*$")
_INT = re.compile(r"[+-]?[0-9]+\Z")


def _scalar(s):
    if s in ("true", "false"):
        return s == "true"
    if _INT.match(s):
        return int(s)
    try:
        return float(s)
    except ValueError:
        return s


def _value(s):
    if s.startswith("[") and s.endswith("]"):
        inner = s[1:-1].strip()
        return [_scalar(x.strip()) for x in inner.split(",")] if inner else []
    return _scalar(s)


def _parse_written(text):
    rows = []
    for raw in text.splitlines():
        line = _COMMENT.sub("", raw).rstrip()
        if line.strip():
            rows.append((len(line) - len(line.lstrip(" ")), line.strip()))
    pos = 0

    def block(indent):
        nonlocal pos
        if rows[pos][1].startswith("- "):
            out = []
            while pos < len(rows) and rows[pos][0] == indent and rows[pos][1].startswith("- "):
                out.append(_value(rows[pos][1][2:].strip()))
                pos += 1
            return out
        out = {}
        while pos < len(rows) and rows[pos][0] == indent:
            key, _, val = rows[pos][1].partition(":")
            pos += 1
            val = val.strip()
            if val:
                out[key] = _value(val)
            elif pos < len(rows) and rows[pos][0] > indent:
                out[key] = block(rows[pos][0])
            else:
                out[key] = None
        return out

    return block(0) if rows else {}
