"""``python scripts/bench``: its command line, and the tune and schedule parts' kernel call,
which must be the Evaluator's own."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def bench(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "scripts/bench", *args], cwd=ROOT, capture_output=True, text=True
    )


def test_help_lists_every_part_and_a_wrong_part_is_refused():
    from bench.__main__ import PARTS

    assert list(PARTS) == [
        *("sim", "tyre", "sensors", "ukf", "tune", "schedule", "datasets", "compile", "sweep"),
        "analysis",
    ]
    shown = bench("--help")
    assert shown.returncode == 0, shown.stderr
    listed = [line.split()[0] for line in shown.stdout.split("parts:\n")[1].splitlines()]
    assert [name for name in listed if name in PARTS] == list(PARTS)
    assert bench("nope").returncode == 2


def test_a_part_prints_its_json(tmp_path):
    done = bench("tyre", "--json", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["format_version"] == 1 and set(out["host_steal_share"]) == {"tyre"}
    assert set(out["tyre_measured"]) >= {"wheel_load_n"}


@pytest.fixture(scope="module")
def evaluator(drives, vehicle):
    from odobench.optimize.tuning.evaluation import Evaluator
    from odobench.sim.sensors.config import SensorConfig

    cases = [drives[name][1] for name in ("circle", "straight")]
    config = SensorConfig.parse("real-um7")
    return Evaluator(cases, config, reps=2, seed=0, purpose="tune", r_xy=vehicle.geometry.r_xy)


def test_the_kernel_arguments_are_the_evaluators_call(evaluator):
    from bench.inputs import kernel_arguments, same_call

    from odobench.estimator.noise import TABLE1
    from odobench.estimator.ukf import run_filters

    sigmas = np.stack([TABLE1.tuned(), TABLE1.tuned() * 3.0])
    evaluation = evaluator.evaluate_sigmas(sigmas, nees=False)
    result = run_filters(**kernel_arguments(evaluator, sigmas))
    assert same_call(result, evaluation)
    other = run_filters(**kernel_arguments(evaluator, sigmas[::-1]))  # another call
    assert not same_call(other, evaluation)
