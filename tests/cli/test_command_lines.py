"""The command lines themselves: every default in --help, --quiet everywhere, progress bars only
on a terminal's stderr, --reps auto, the Dask dashboard's link."""

import argparse
import importlib
import io

import pytest

from odobench import progress as progress_module
from odobench.commands import common
from odobench.commands.main import COMMANDS
from odobench.optimize.tuning import tune
from odobench.optimize.tuning.sweep import dashboard_link


def parser_and_help(command: str, monkeypatch, capsys) -> tuple[argparse.ArgumentParser, str]:
    """The command's parser (as its main builds it) and its --help text."""
    seen = []
    original = common.ArgumentParser.print_help

    def record(self, file=None):
        seen.append(self)
        return original(self, file)

    monkeypatch.setattr(common.ArgumentParser, "print_help", record)
    module = importlib.import_module(f"odobench.commands.{COMMANDS[command][0]}")
    with pytest.raises(SystemExit) as exit_:
        module.main(["--help"])
    assert exit_.value.code == 0
    assert len(seen) == 1, f"{command}: its parser is not odobench's ArgumentParser"
    return seen[0], capsys.readouterr().out


def shown_default(action) -> bool:
    """Whether an option has a default worth showing (not None, False, [] or a suppressed)."""
    d = action.default
    return not (d is None or d is False or d is argparse.SUPPRESS or d == [])


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_option_with_a_default_shows_it_in_help(command, monkeypatch, capsys):
    parser, text = parser_and_help(command, monkeypatch, capsys)
    flat = " ".join(text.split())
    formatter = parser._get_formatter()
    for action in parser._actions:
        if not shown_default(action) or isinstance(action, argparse._HelpAction):
            continue
        name = "/".join(action.option_strings) or action.dest
        assert action.help, f"{command} {name}: no help string (its default is not shown)"
        expanded = " ".join(formatter._expand_help(action).split())
        assert str(action.default) in expanded, f"{command} {name}: help hides its default"
        assert expanded in flat, f"{command} {name}: not in --help as expanded"


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_command_takes_quiet(command, monkeypatch, capsys):
    parser, text = parser_and_help(command, monkeypatch, capsys)
    assert "--quiet" in text
    assert any(a.dest == "quiet" for a in parser._actions)


@pytest.mark.parametrize(
    ("command", "option", "default"),
    [
        ("tune", "--particles", "16"),
        ("tune", "--iters", "20"),
        ("tune", "--reps", "8"),
        ("sweep", "--tune-on", "DSE"),
        ("demo", "--sensors", "real-um7"),
        ("validate", "--reps", "8"),
        ("example-log", "--maneuver", "garage-right-45"),
    ],
)
def test_the_issues_examples(command, option, default, monkeypatch, capsys):
    _, text = parser_and_help(command, monkeypatch, capsys)
    entry = " ".join(text.split("\n  " + option, 1)[1].split("\n  -", 1)[0].split())
    assert f"(default: {default})" in entry


def test_parsing_sets_quiet_and_resets_it():
    p = common.ArgumentParser(prog="x")
    try:
        assert p.parse_args(["--quiet"]).quiet and progress_module.is_quiet()
        assert not p.parse_args([]).quiet and not progress_module.is_quiet()
        assert p.parse_args(["-q"]).quiet
    finally:
        progress_module.set_quiet(False)


class Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize(
    ("tty", "quiet", "enabled", "drawn"),
    [
        (True, False, True, True),
        (False, False, True, False),  # a log file: no bar lines
        (True, True, True, False),  # --quiet
        (True, False, False, False),  # the library's progress=False
    ],
)
def test_progress_bars_only_on_a_terminal_and_never_quiet(
    tty, quiet, enabled, drawn, monkeypatch, capsys
):
    err = Terminal() if tty else io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    progress_module.set_quiet(quiet)
    try:
        assert list(progress_module.progress(range(3), desc="work", enabled=enabled)) == [0, 1, 2]
        bar = progress_module.progress(total=2, desc="manual", enabled=enabled)
        bar.update(1)
        bar.set_postfix(e_rp="0.1")
        bar.close()
        progress_module.say("chatter")
    finally:
        progress_module.set_quiet(False)
    assert ("work" in err.getvalue()) == drawn
    assert capsys.readouterr().out == ("" if quiet else "chatter\n")  # bars never on stdout


def test_reps_auto_is_taken_and_a_count_passes_through():
    assert common.reps_arg("auto") == "auto" and common.reps_arg("4") == 4
    with pytest.raises(argparse.ArgumentTypeError):
        common.reps_arg("many")
    common.check_noise_args("auto", 0)  # 'auto' passes the early check
    assert tune.resolve_reps(3, [], None, seed=0, r_xy=None) == (3, [])


class FakeClient:
    def __init__(self, link):
        self.link = link

    @property
    def dashboard_link(self):
        if isinstance(self.link, Exception):
            raise self.link
        return self.link


@pytest.mark.parametrize(
    ("link", "expected"),
    [
        ("http://127.0.0.1:8787/status", "http://127.0.0.1:8787/status"),
        ("", None),  # a LocalCluster without bokeh
        (KeyError("dashboard"), None),  # a remote scheduler serving none
    ],
)
def test_the_dashboard_link_when_there_is_one(link, expected, monkeypatch):
    from odobench.optimize.tuning import sweep

    monkeypatch.setattr(sweep, "dashboard_installed", lambda: True)
    assert dashboard_link(FakeClient(link)) == expected
    monkeypatch.setattr(sweep, "dashboard_installed", lambda: False)  # no bokeh: no dead link
    assert dashboard_link(FakeClient(link)) is None


def test_validate_writes_every_repetitions_track_under_out(tmp_path, odobench_cli, drive_cache):
    args = ("validate", "--sensors", "real-um7", "--sigmas", "table1", "--dataset", "DSE")
    args += ("--reps", 2, "--cache", drive_cache, "--export-tum")
    r = odobench_cli(*args)
    assert r.returncode == 2 and "give --out" in r.stderr
    r = odobench_cli(*args, "--out", tmp_path / "v")
    assert r.returncode == 0, r.stderr
    tum = tmp_path / "v" / "tum"
    estimates = sorted(tum.glob("*.rep*.table1.tum"))
    assert len(estimates) == 2 * len(list(tum.glob("*.reference.tum"))) > 0
    assert (tmp_path / "v" / "validate.json").exists()
