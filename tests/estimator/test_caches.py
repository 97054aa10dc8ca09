"""Caches live under the user's cache directory, never in the package or the source tree;
importing deletes nothing, the kernel's first run drops stale cached kernels."""

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

import odobench
from odobench.estimator import ukf
from odobench.sim import cache

SOURCE_TREE = Path(odobench.__file__).resolve().parent.parent


def _python(code: str, **env: str) -> str:
    drop = ("NUMBA_CACHE_DIR", "NUMBA_CPU_FEATURES", "ODOBENCH_CACHE")
    base = {k: v for k, v in os.environ.items() if k not in drop}
    out = subprocess.run(
        [sys.executable, "-c", code], env={**base, **env}, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_drive_cache_defaults_to_the_user_cache_and_odobench_cache_wins(monkeypatch, tmp_path):
    monkeypatch.delenv("ODOBENCH_CACHE", raising=False)
    assert cache.cache_dir() == odobench.CACHE_DIR / "drives"
    assert not cache.cache_dir().resolve().is_relative_to(SOURCE_TREE)
    monkeypatch.setenv("ODOBENCH_CACHE", str(tmp_path / "env"))
    assert cache.cache_dir() == tmp_path / "env"
    assert cache.cache_dir(tmp_path / "arg") == tmp_path / "arg"


def test_importing_odobench_leaves_numba_alone():
    code = (
        "import os, sys\n"
        "numba_env = lambda: {k: v for k, v in os.environ.items() if k.startswith('NUMBA_')}\n"
        "before = numba_env()\n"
        "import odobench\n"
        "print('numba' in sys.modules, numba_env() == before)"
    )
    assert _python(code) == "False True"


def test_numba_caches_in_the_user_cache_unless_numba_cache_dir_is_set(tmp_path):
    code = (
        "import numba, odobench.estimator.ukf as u\n"
        "print(numba.config.CACHE_DIR, u.kernel_folder(), sep='|')"
    )
    numba_dir, folder = _python(code, XDG_CACHE_HOME=str(tmp_path)).split("|")
    assert Path(numba_dir) == tmp_path / "odobench" / "numba"
    assert Path(folder).parent == Path(numba_dir)
    own = tmp_path / "own"
    out = _python(code, XDG_CACHE_HOME=str(tmp_path), NUMBA_CACHE_DIR=str(own))
    numba_dir, folder = out.split("|")
    assert Path(numba_dir) == own and Path(folder).parent == own


def test_numba_imported_first_still_caches_in_the_user_cache(tmp_path):
    code = "import numba, odobench.estimator.ukf\nprint(numba.config.CACHE_DIR)"
    assert Path(_python(code, XDG_CACHE_HOME=str(tmp_path))) == tmp_path / "odobench" / "numba"


def test_the_kernel_is_cached_in_its_folder_outside_the_source_tree():
    ukf.compile_kernel()
    folder = ukf.kernel_folder()
    assert list(folder.glob("ukf._filter_chunk-*.nbi"))  # numba's index of the kernel
    assert list(folder.glob("ukf.deps-*.stamp"))
    assert not folder.resolve().is_relative_to(SOURCE_TREE)


# In a fresh process whose kernel folder holds stale kernels: what importing the kernel left,
# and what its first run (a call refused before the kernel runs: no compile) left.
IMPORT_THEN_RUN = """
import numpy as np
from pathlib import Path

import pytest
from odobench.estimator import ukf
folder = ukf.kernel_folder()
print(sorted(p.name for p in folder.iterdir()))
try:
    ukf.run_filters(np.ones((1, 2, 9)), rows=np.zeros(1, int), q_diag=-np.ones((1, 10)),
                    r_diag=np.ones((1, 9)), start_poses=np.zeros((1, 3)), r_xy=np.ones((4, 2)),
                    dt=0.01)
except Exception as e:
    print(type(e).__name__)
print(sorted(p.name for p in folder.iterdir()))
"""


def test_importing_deletes_nothing_and_the_first_run_drops_stale_kernels(tmp_path):
    code = "import odobench.estimator.ukf as u\nprint(u.kernel_folder())"
    folder = Path(_python(code, NUMBA_CACHE_DIR=str(tmp_path)))
    folder.mkdir(parents=True, exist_ok=True)  # numba creates it as the module defines kernels
    stale = ["ukf._filter_chunk-1.py311.nbi", "ukf._filter_chunk-1.py311.1.nbc"]
    names = sorted([*stale, "ukf.deps-0123456789abcdef.stamp", "fastmath.sincos-1.py311.nbi"])
    for name in names:
        (folder / name).touch()
    imported, error, ran = _python(IMPORT_THEN_RUN, NUMBA_CACHE_DIR=str(tmp_path)).splitlines()
    assert imported == str(names)
    assert error == "OdobenchError"
    left = ast.literal_eval(ran)
    assert left[0] == "fastmath.sincos-1.py311.nbi"  # not the kernel's: kept
    assert len(left) == 2 and left[1].startswith("ukf.deps-") and left[1] != names[-1]


def test_stale_kernels_are_dropped_when_the_modules_below_change(tmp_path):
    stale = [tmp_path / n for n in ("ukf._step-1.py311.nbi", "ukf._step-1.py311.1.nbc")]
    old_stamp = tmp_path / "ukf.deps-0123456789abcdef.stamp"
    other = tmp_path / "fastmath.sincos-1.py311.nbi"  # not ukf's: kept
    for f in (*stale, old_stamp, other):
        f.touch()
    ukf.drop_stale_kernels(tmp_path)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert other.name in left and not any(f.exists() for f in (*stale, old_stamp))
    (stamp,) = tmp_path.glob("ukf.deps-*.stamp")
    # with the stamp of the current modules, kernels compiled since are kept
    for f in stale:
        f.touch()
    ukf.drop_stale_kernels(tmp_path)
    assert all(f.exists() for f in stale) and stamp.exists()


def test_a_new_cache_folder_is_created_and_stamped(tmp_path):
    folder = tmp_path / "numba" / "estimator_x"
    ukf.drop_stale_kernels(folder)
    assert [p.name.startswith("ukf.deps-") for p in folder.iterdir()] == [True]


# whether the process had the kernel compiled, and whether it compiled it itself (in-process
# compiles would give other bits than the cache: ``ukf._load_or_compile``)
COMPILE_AND_SAY = """
from odobench.estimator import ukf
ukf.compile_kernel()
print(ukf.compiled_here(), sum(ukf._filter_chunk.stats.cache_misses.values()) > 0)
"""


@pytest.mark.slow  # one cold compile (half a minute) with three processes waiting on it
def test_processes_sharing_a_cold_cache_compile_the_kernel_once(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", COMPILE_AND_SAY], env=env, stdout=subprocess.PIPE, text=True
        )
        for _ in range(4)
    ]
    said = [p.communicate(timeout=1200)[0].strip() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    # one had it compiled (by its child), three loaded it; none compiled in-process
    assert sorted(said) == ["False False", "False False", "False False", "True False"]
