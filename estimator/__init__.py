"""The odometry filter (numpy/numba only; knows nothing of MuJoCo, rerun or Dask)."""
