"""odobench: a MuJoCo test bench for the UKF odometry of vehicles with four steerable wheels.

``odobench.sim`` (the world: vehicle, tyres, maneuvers, drives, sensors), ``odobench.estimator``
(the filter), ``odobench.optimize`` (tuning, real drives, reports), ``odobench.commands`` (the
``odobench`` command line). The subpackages live in the repository's top-level folders.
"""

__version__ = "0.1.0"
