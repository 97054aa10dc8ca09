"""Caches live under the user's cache directory, never in the package or the source tree."""

import os
import subprocess
import sys
from pathlib import Path

import numba

import odobench
from odobench.estimator import ukf
from odobench.sim import cache

SOURCE_TREE = Path(odobench.__file__).resolve().parent.parent


def _python(code: str, **env: str) -> str:
    base = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "ODOBENCH_CACHE")}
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


def test_numba_caches_in_the_user_cache_unless_numba_cache_dir_is_set(tmp_path):
    code = (
        "import numba, odobench.estimator.ukf as u\n"
        "print(numba.config.CACHE_DIR, u.kernel_folder(), u.kernel_folder().is_dir(), sep='|')"
    )
    numba_dir, folder, exists = _python(code, XDG_CACHE_HOME=str(tmp_path)).split("|")
    assert Path(numba_dir) == tmp_path / "odobench" / "numba"
    assert Path(folder).parent == Path(numba_dir) and exists == "True"
    assert list(Path(folder).glob("ukf.deps-*.stamp"))  # a new folder is stamped at once
    own = tmp_path / "own"
    out = _python(code, XDG_CACHE_HOME=str(tmp_path), NUMBA_CACHE_DIR=str(own))
    numba_dir, _, _ = out.split("|")
    assert Path(numba_dir) == own, out


def test_numba_imported_first_still_caches_in_the_user_cache(tmp_path):
    code = "import numba, odobench\nprint(numba.config.CACHE_DIR)"
    assert Path(_python(code, XDG_CACHE_HOME=str(tmp_path))) == tmp_path / "odobench" / "numba"


def test_kernel_folder_is_where_numba_caches_the_kernels():
    assert numba.config.CACHE_DIR  # odobench set it
    assert Path(ukf._filter_chunk._cache._cache_path) == ukf.kernel_folder()
    assert not ukf.kernel_folder().resolve().is_relative_to(SOURCE_TREE)


def test_stale_kernels_are_dropped_when_the_modules_below_change(tmp_path):
    stale = [tmp_path / n for n in ("ukf._step-1.py311.nbi", "ukf._step-1.py311.1.nbc")]
    old_stamp = tmp_path / "ukf.deps-0123456789abcdef.stamp"
    other = tmp_path / "fastmath.sincos-1.py311.nbi"  # not ukf's: kept
    for f in (*stale, old_stamp, other):
        f.touch()
    ukf._drop_stale_kernels(tmp_path)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert other.name in left and not any(f.exists() for f in (*stale, old_stamp))
    (stamp,) = tmp_path.glob("ukf.deps-*.stamp")
    # with the stamp of the current modules, kernels compiled since are kept
    for f in stale:
        f.touch()
    ukf._drop_stale_kernels(tmp_path)
    assert all(f.exists() for f in stale) and stamp.exists()


def test_a_new_cache_folder_is_created_and_stamped(tmp_path):
    folder = tmp_path / "numba" / "estimator_x"
    ukf._drop_stale_kernels(folder)
    assert [p.name.startswith("ukf.deps-") for p in folder.iterdir()] == [True]
