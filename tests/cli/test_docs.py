"""The docs against the code: the generated CLI reference is current, every documented command
line names a real subcommand with options its parser has, and every relative link resolves."""

import importlib.util
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The hand-written pages whose command lines are checked; docs/cli.md is generated and
# checked against the parsers as a whole instead.
MANUALS = [
    ROOT / "README.md",
    *sorted(p for p in (ROOT / "docs").glob("*.md") if p.name != "cli.md"),
    ROOT / "results" / "README.md",
    *sorted((ROOT / "results").glob("*/README.md")),
]
LINKED = [*MANUALS, ROOT / "docs" / "cli.md", ROOT / "BENCHMARKS.md"]
SHELL_FENCES = {"", "bash", "sh", "shell", "console"}
FLAG = re.compile(r"(?<![\w-])--[a-z0-9][a-z0-9-]*")
BENCH_SCRIPT = ROOT / "scripts" / "bench"


def _generator():
    spec = importlib.util.spec_from_file_location(
        "cli_reference", ROOT / "scripts" / "cli_reference.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


cli_reference = _generator()


def shell_lines(page: Path) -> list[str]:
    """The command lines of a page's shell code blocks, continuations joined, comments cut."""
    lines, fence, pending = [], None, ""
    for raw in page.read_text(encoding="utf-8").splitlines():
        stripped = raw.strip()
        if stripped.startswith("```"):
            fence = None if fence is not None else stripped[3:].strip()
            continue
        if fence is None or fence not in SHELL_FENCES:
            continue
        line = pending + stripped
        if line.endswith("\\"):
            pending = line[:-1] + " "
            continue
        pending = ""
        line = re.sub(r"\s+#.*$", "", line).removeprefix("$ ")
        if line and not line.startswith("#"):
            lines.append(line)
    return lines


def commands_in(line: str) -> list[list[str]]:
    """Each simple command of a shell line as words, `.venv/bin/` and `-m` spellings unified:
    ['odobench', 'tune', ...] or ['scripts/bench', ...]."""
    out = []
    for segment in re.split(r"&&|\|\||;|\||&(?!\d)", line):
        try:
            words = shlex.split(segment)
        except ValueError:
            words = segment.split()
        words = [w.removeprefix(".venv/bin/") for w in words]
        if words[:3] in (["python", "-m", "odobench"], ["python3", "-m", "odobench"]):
            words = ["odobench", *words[3:]]
        if words[:1] in (["python"], ["python3"]) and words[1:2] == ["scripts/bench"]:
            words = words[1:]
        if words[:1] in (["odobench"], ["scripts/bench"]):
            out.append(words)
    return out


def documented(prefix: str) -> list[tuple[Path, list[str]]]:
    return [
        (page, words)
        for page in MANUALS
        for line in shell_lines(page)
        for words in commands_in(line)
        if words[0] == prefix
    ]


@pytest.fixture(scope="module")
def helps() -> dict[str, str]:
    """subcommand -> its --help text, at the reference's width."""
    return {
        name: cli_reference.help_text(module, name)
        for name, module in cli_reference.commands().items()
    }


def test_the_cli_reference_is_what_the_parsers_print():
    page = ROOT / "docs" / "cli.md"
    assert page.read_text(encoding="utf-8") == cli_reference.render(), (
        "docs/cli.md is stale: run python scripts/cli_reference.py"
    )


def test_the_docs_show_odobench_commands():
    # a parser that found nothing would pass every check below
    assert len(documented("odobench")) >= 20


def test_every_documented_odobench_command_exists_and_its_help_runs(helps):
    for page, words in documented("odobench"):
        assert len(words) > 1, f"{page.name}: `{' '.join(words)}` names no subcommand"
        assert words[1] in helps, f"{page.name}: `odobench {words[1]}` is no subcommand"
        assert helps[words[1]].startswith(f"usage: odobench {words[1]}")


def test_every_documented_option_is_in_its_parser(helps):
    for page, words in documented("odobench"):
        known = set(FLAG.findall(helps[words[1]]))
        for flag in FLAG.findall(" ".join(words[2:])):
            assert flag in known, f"{page.name}: `odobench {words[1]}` has no option {flag}"


def test_documented_bench_commands_run():
    lines = documented("scripts/bench")
    if not BENCH_SCRIPT.is_dir():
        pytest.skip("scripts/bench is not on this branch yet (it leaves the package by merge)")
    run = subprocess.run(
        [sys.executable, str(BENCH_SCRIPT), "--help"], cwd=ROOT, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    known = set(FLAG.findall(run.stdout))
    for page, words in lines:
        for flag in FLAG.findall(" ".join(words[1:])):
            assert flag in known, f"{page.name}: `python scripts/bench` has no option {flag}"


LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def anchors(page: Path) -> set[str]:
    """The heading anchors GitHub makes of a page: lower case, punctuation dropped, spaces
    to hyphens."""
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    headings = re.findall(r"^#+\s+(.*?)\s*$", text, flags=re.M)
    return {re.sub(r"[^\w\- ]", "", h.lower()).replace(" ", "-") for h in headings}


def test_every_relative_link_resolves():
    broken = []
    for page in LINKED:
        if not page.exists():
            continue
        text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
        for target in LINK.findall(text):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            file, _, anchor = target.partition("#")
            path = (page.parent / file).resolve()
            if not path.exists():
                broken.append(f"{page.relative_to(ROOT)}: {target}")
            elif anchor and path.suffix == ".md" and anchor not in anchors(path):
                broken.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert not broken, "broken links:\n" + "\n".join(broken)
