"""odobench: a MuJoCo test bench for the UKF odometry of vehicles with four steerable wheels.

``odobench.sim`` (the world: vehicle, tyres, maneuvers, drives, sensors), ``odobench.estimator``
(the filter), ``odobench.optimize`` (tuning, real drives, reports), ``odobench.commands`` (the
``odobench`` command line). The subpackages live in the repository's top-level folders.

Caches live under the user's cache directory (``CACHE_DIR``, e.g. ``~/.cache/odobench``), never
in the installed package or the source tree: the Drive cache in ``drives/`` (unless
``$ODOBENCH_CACHE`` names another folder) and numba's compiled kernels in ``numba/`` (unless
``$NUMBA_CACHE_DIR`` names another; ``odobench.estimator.compile_settings`` sets it where a
module defines compiled functions). Importing ``odobench`` neither imports numba nor sets its
environment.
"""

from pathlib import Path

import platformdirs

__version__ = "0.1.0"

CACHE_DIR = Path(platformdirs.user_cache_dir("odobench", appauthor=False))
