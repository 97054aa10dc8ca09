"""The versions of the packages a result depends on, recorded with it (one home)."""

import os
import platform
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path

PACKAGES = ("odobench", "mujoco", "numpy", "numba", "pyswarms", "cmaes")


@lru_cache
def _lookup(packages: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    def version(package: str) -> str:
        try:
            return metadata.version(package)
        except metadata.PackageNotFoundError:
            return "unknown"

    return tuple((p, version(p)) for p in packages)


def versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """{package: installed version, or "unknown"} for ``packages``, in their order (a new dict
    each call; looked up once per process)."""
    return dict(_lookup(tuple(packages)))


def machine() -> dict[str, object]:
    """The machine a result was computed on: CPU model (Linux's /proc/cpuinfo, else the
    platform's name for it), logical cores, OS and Python."""
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next(
                (line.split(":", 1)[1].strip() for line in f if line.startswith("model name")),
                cpu,
            )
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
    }


def code_version() -> str:
    """The source's git commit (short; '-dirty' with uncommitted changes), or 'unknown'
    outside a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
        )
    except OSError:
        return "unknown"
    if commit.returncode != 0:
        return "unknown"
    return commit.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
