"""The schedule part's replay of the kernel's lanes: known answers."""

from types import SimpleNamespace

import numpy as np
from bench.lanes import filter_steps, lane_span

from odobench.estimator import model
from odobench.estimator.lane_algebra import C


def test_lanes_take_the_next_filter_as_their_own_ends_and_run_to_the_last():
    assert lane_span(np.full(C, 10), C) == 10
    assert lane_span(np.full(C + 1, 10), C) == 20  # one filter waits for a lane
    short_first = np.array([1] * (C - 1) * 100 + [100])
    assert lane_span(short_first, C) == 198  # 98 or 99 steps of short ones, then 100 on one lane
    assert lane_span(short_first[::-1], C) == 100  # longest first: the short ones fill in
    assert lane_span(np.array([3, 1, 2]), 2) == 3 and lane_span(np.array([1, 1, 3]), 2) == 4


def test_each_filter_ran_to_its_divergence_its_loss_or_its_series_end():
    result = SimpleNamespace(
        diverged_at=np.array([-1, 40, -1, -1]), lost_at=np.array([-1, -1, 7, -1])
    )
    lengths = np.array([100, 100, 100, 1])
    np.testing.assert_array_equal(
        filter_steps(result, lengths), [99, 40, 7 + model.LOST_STEPS - 1, 0]
    )
