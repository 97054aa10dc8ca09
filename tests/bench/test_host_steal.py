"""The host's steal share from /proc/stat readings: known answers."""

import pytest
from bench.host_steal import cpu_times, parse_cpu_times, rounded, steal_share

STAT_BEFORE = """cpu  2168737 152949 98477 1875711 3858 0 2172 64409 0 0
cpu0 838297 39583 36382 1247875 850 0 655 36092 0 0
intr 123 4 5
"""
STAT_AFTER = """cpu  2169269 152949 98619 1876542 3951 0 2183 65009 7 0
cpu0 838500 39583 36400 1248000 860 0 660 36300 0 0
"""


def test_the_steal_share_is_stolen_ticks_over_all_ticks_guest_time_left_out():
    before, after = parse_cpu_times(STAT_BEFORE), parse_cpu_times(STAT_AFTER)
    assert before == (2168737, 152949, 98477, 1875711, 3858, 0, 2172, 64409, 0, 0)
    # deltas: user 532, system 142, idle 831, iowait 93, softirq 11, steal 600 (guest 7 is
    # in user already): 600 of 2209 ticks
    assert steal_share(before, after) == pytest.approx(600 / 2209, rel=1e-12)
    assert rounded(steal_share(before, after)) == 0.272
    assert steal_share(before, before) is None  # no time passed
    assert steal_share(None, after) is None and steal_share(before, None) is None
    assert rounded(None) is None


def test_two_snapshots_read_from_files_give_their_share(tmp_path):
    """cpu_times reads the aggregate line of a stat file: the snapshots' share, 600 of 2209."""
    first, second = tmp_path / "stat1", tmp_path / "stat2"
    first.write_text(STAT_BEFORE)
    second.write_text(STAT_AFTER)
    assert steal_share(cpu_times(first), cpu_times(second)) == pytest.approx(600 / 2209)


def test_an_unreadable_or_malformed_stat_file_reads_as_none(tmp_path):
    assert cpu_times(tmp_path / "missing") is None
    (tmp_path / "old").write_text("cpu  1 2 3 4 5 6 7\n")  # no steal column
    assert cpu_times(tmp_path / "old") is None


def test_a_stat_text_without_the_cpu_line_or_its_steal_column_is_refused():
    with pytest.raises(ValueError, match="no aggregate cpu line"):
        parse_cpu_times("cpu0 1 2 3 4 5 6 7 8\n")
    with pytest.raises(ValueError, match="steal column"):
        parse_cpu_times("cpu  1 2 3 4 5 6 7\n")
