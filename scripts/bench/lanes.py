"""The kernel's lanes replayed: how many steps a thread's C lanes run for a given order of
filters, each lane taking the next filter waiting when its own ends (as the kernel's lanes
do, ``odobench.estimator.ukf``), the thread running until its last lane ends."""

import heapq

import numpy as np


def lane_span(steps: np.ndarray, lanes: int) -> int:
    """Steps ``lanes`` lanes run for filters of ``steps`` (F,) filter-steps each, taken in
    this order."""
    ends = [0] * lanes
    for n in np.asarray(steps).tolist():
        heapq.heappush(ends, heapq.heappop(ends) + n)
    return max(ends)


def filter_steps(result, lengths: np.ndarray) -> np.ndarray:
    """(F,) the steps each filter of a FilterResult ran: up to the step it diverged at, or
    the last step it ran before it was found lost (``model.LOST_STEPS`` after its first step
    out of bounds), else its series' ``lengths`` (F,) − 1."""
    from odobench.estimator import model

    lost = np.where(result.lost_at >= 0, result.lost_at + model.LOST_STEPS - 1, lengths - 1)
    return np.where(result.diverged_at >= 0, result.diverged_at, lost)
