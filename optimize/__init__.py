"""Tuning, real drives and reports, each a subpackage (``tuning``, ``realdrive``, ``report``)."""
