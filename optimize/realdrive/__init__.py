"""Real drives: the CSV log, geometry and marks files, trilateration (eq. 7), scoring."""
