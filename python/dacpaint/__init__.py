"""dacpaint from Python: the fixed-point cerebellum and controller core, bit for bit, and whole runs, with numpy.

    import dacpaint
    cfg = dacpaint.load_config("configs/default.yaml", {"cerebellum.k_noi": 0.5})
    r = dacpaint.run(cfg, "adaptive", seed=1)
    r.summary["us_frac_last"], r.trace["cr"]

See docs/python.md.
"""

from .cerebellum import Cerebellum
from .config import Config, ConfigError, default_config, load_config
from .controller import Controller
from .experiment import CONDITIONS, SUMMARY_COLUMNS, TRACE_DTYPE, TRACE_DTYPE_DIRECTION, Run, run
from .vision import Perception

__version__ = "0.1.0"
__all__ = [
    "CONDITIONS", "Cerebellum", "Config", "ConfigError", "Controller", "Perception", "Run", "SUMMARY_COLUMNS",
    "TRACE_DTYPE", "TRACE_DTYPE_DIRECTION",
    "default_config", "load_config", "run",
]
