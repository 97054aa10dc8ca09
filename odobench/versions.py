"""The versions of the packages a result depends on, recorded with it (one home)."""

from functools import lru_cache
from importlib import metadata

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
