"""The host's steal share from /proc/stat readings: known answers."""

import pytest

from odobench.host_steal import cpu_times, parse_cpu_times, steal_share

STAT_BEFORE = """cpu  2168737 152949 98477 1875711 3858 0 2172 64409 0 0
cpu0 838297 39583 36382 1247875 850 0 655 36092 0 0
intr 123 4 5
"""
STAT_AFTER = """cpu  2169269 152949 98619 1876542 3951 0 2183 65009 7 0
cpu0 838500 39583 36400 1248000 860 0 660 36300 0 0
"""


def test_the_steal_share_is_stolen_ticks_over_all_ticks_guest_time_left_out():
    before, after = parse_cpu_times(STAT_BEFORE), parse_cpu_times(STAT_AFTER)
    assert before[:8] == (2168737, 152949, 98477, 1875711, 3858, 0, 2172, 64409)
    # deltas: user 532, system 142, idle 831, iowait 93, softirq 11, steal 600 (guest 7 is
    # in user already): 600 of 2209 ticks
    assert steal_share(before, after) == pytest.approx(600 / 2209, rel=1e-12)
    assert steal_share(before, before) is None  # no time passed
    assert steal_share(None, after) is None and steal_share(before, None) is None


def test_a_stat_text_without_the_cpu_line_or_its_steal_column_is_refused():
    with pytest.raises(ValueError, match="no aggregate cpu line"):
        parse_cpu_times("cpu0 1 2 3 4 5 6 7 8\n")
    with pytest.raises(ValueError, match="steal column"):
        parse_cpu_times("cpu  1 2 3 4 5 6 7\n")


def test_this_machine_reads_or_says_none():
    times = cpu_times()
    assert times is None or (len(times) >= 8 and all(t >= 0 for t in times))
