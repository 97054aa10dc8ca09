"""Tuning: the criterion (eq. 4), evaluating σ's, optimizers, tuning, the sensitivity sweep."""
