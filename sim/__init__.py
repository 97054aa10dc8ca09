"""Simulation side of odobench: the MuJoCo vehicle, kinematics, maneuvers, drives, sensors.

Modules are imported explicitly (``from sim.drive import simulate``) so that importing a light
module such as :mod:`sim.kinematics` never loads MuJoCo.
"""
