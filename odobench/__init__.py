"""odobench: a MuJoCo test bench for the UKF odometry of vehicles with four steerable wheels.

``odobench.sim`` (the world: vehicle, tyres, maneuvers, drives, sensors), ``odobench.estimator``
(the filter), ``odobench.optimize`` (tuning, real drives, reports), ``odobench.commands`` (the
``odobench`` command line). The subpackages live in the repository's top-level folders.

Caches live under the user's cache directory (``CACHE_DIR``, e.g. ``~/.cache/odobench``), never
in the installed package or the source tree: the Drive cache in ``drives/`` (unless
``$ODOBENCH_CACHE`` names another folder) and numba's compiled kernels in ``numba/`` (unless
``$NUMBA_CACHE_DIR`` names another; set here, before any odobench module imports numba). On
CPUs with AVX-512 numba's code generator is told to prefer 512-bit vectors (``vector_width``:
faster, the same results), also before numba starts.
"""

import os
import sys
from pathlib import Path

import platformdirs

from odobench.vector_width import prefer_wide_vectors

__version__ = "0.1.0"

CACHE_DIR = Path(platformdirs.user_cache_dir("odobench", appauthor=False))

os.environ.setdefault("NUMBA_CACHE_DIR", str(CACHE_DIR / "numba"))
if "numba" in sys.modules:  # numba read its environment before this: tell its config directly
    _numba_config = sys.modules["numba"].config
    if not _numba_config.CACHE_DIR:
        _numba_config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]

prefer_wide_vectors()
