"""The MJCF models (vehicle, scene, tyre rig), shipped as package data of ``odobench.models``."""
