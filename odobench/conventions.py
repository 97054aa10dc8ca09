"""The conventions every layer shares, one home each: the wheel order, the sample time and the
order of the measurements (eq. 2), which the simulated sensors, the filter and the real-drive
logs all use."""

WHEELS = ("fl", "fr", "rl", "rr")
SAMPLE_TIME = 0.01  # s, 100 Hz signals
MEAS_NAMES = (  # the observation order of eq. 2: wheel speeds, yaw rate, steering angles
    *(f"wheel_speed_{w}" for w in WHEELS),
    "yaw_rate",
    *(f"steer_{w}" for w in WHEELS),
)
