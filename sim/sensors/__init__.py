"""Sensor error models (paper section IV): wheel encoders, steering angle sensors, gyroscope.

``config`` holds the sensor classes of Tables 3 and 4 and the real-sensor presets of Table 6;
``wheel``, ``steering`` and ``gyro`` are the error models; ``corrupt`` turns a Drive's ideal
signals into Monte-Carlo measurements; ``measurements`` is their file.
"""
