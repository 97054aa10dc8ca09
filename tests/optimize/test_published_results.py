"""The published studies' reports and figures regenerate byte for byte from their stored data:
each study's ``render`` reads only what its ``run`` wrote."""

import json
from pathlib import Path

import pytest

from odobench.optimize.report.compare_report import dataset_samples
from odobench.optimize.studies import budget, compare, errorbudget, factors, optimizers

RESULTS = Path(__file__).resolve().parents[2] / "results"


def _regenerated(written: list[Path], published: Path) -> None:
    assert len(written) >= 2
    for path in written:
        original = published / path.name
        assert path.read_bytes() == original.read_bytes(), f"{original} does not regenerate"


@pytest.mark.parametrize("study", [budget, optimizers])
def test_study_reports_regenerate(tmp_path, study):
    name = study.__name__.rpartition(".")[2]
    report = json.loads((RESULTS / name / f"{name}.json").read_text())
    _regenerated(study.render(tmp_path, report), RESULTS / name)


def test_the_comparison_regenerates(tmp_path, datasets):
    """Its claims weigh the datasets' sizes: those of the clean world's physics, which the
    ideal world keeps to the last bit."""
    report = json.loads((RESULTS / "compare" / "compare.json").read_text())
    samples = dataset_samples({d: data.cases for d, data in datasets.items()})
    _regenerated(compare.render(tmp_path, report, samples), RESULTS / "compare")


@pytest.mark.parametrize(
    "folder", ["errorbudget-real-um7", "prediction-real-um7", "prediction-real-bno055"]
)
def test_error_budgets_regenerate(tmp_path, folder):
    published = RESULTS / "realworld" / folder
    report = json.loads((published / "errorbudget.json").read_text())
    _regenerated(list(errorbudget.render(tmp_path, report)), published)


@pytest.mark.parametrize(("folder", "tuned_on"), [("factors", "DSE"), ("factors-untuned", "none")])
def test_factor_ratios_regenerate_from_the_published_sweeps(
    tmp_path, monkeypatch, folder, tuned_on
):
    monkeypatch.chdir(RESULTS.parent)  # factors.json names the sweeps as given
    published = RESULTS / "realworld" / folder
    sweeps = json.loads((published / "factors.json").read_text())["sweeps"]
    spec = factors.FactorsSpec(tuple(Path(s) for s in sweeps), tuned_on=tuned_on)
    factors.run(spec, tmp_path)
    _regenerated([tmp_path / "factors.json", tmp_path / "factors.md"], published)
