"""Metrics, objective, PSO tuning, validation, sensitivity sweep and reports."""
