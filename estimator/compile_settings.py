"""numba's settings for the compiled kernels: where it caches them and how wide its vectors are.

numba reads both when a module defines a compiled function: the cache directory when the
function is created with ``cache=True`` (its cache locator is chosen then), the CPU features
when the process creates its first compiled function (numba's code generator is set up then).
So every odobench module that defines numba functions calls ``apply()`` after importing numba
and before its first ``@numba.njit``; the first call in a process decides, later ones change
nothing. Nothing is set on importing ``odobench`` itself.

Cache directory: ``$NUMBA_CACHE_DIR`` where set, else ``numba/`` in the user's cache
directory (``odobench.CACHE_DIR``), never the installed package or the source tree. The
environment variable is set too, so that processes started from this one (Dask's workers)
cache in the same place.

Vector width: LLVM's x86 tuning for Intel's AVX-512 cores (Skylake-X to Sapphire Rapids)
prefers 256-bit vectors (on the older ones the wide units lowered the clock), and numba passes
that choice on. The UKF's loops over lanes are compute-bound and run faster with 512-bit
vectors (BENCHMARKS.md). LLVM's tuning for AMD's Zen 4 has no such preference: there the
kernels are 512-bit already and this changes nothing. The results are the same to the last
bit: every lane does the same IEEE operations whatever the vector width (contraction into
FMAs is the only floating-point flag, and no sum is reassociated across lanes; the tests
compare the kernel's outputs at both widths). So where the host has AVX-512F, numba's CPU
features get LLVM's tuning flag ``-prefer-256-bit`` (``WIDE``) appended, unless
``$NUMBA_CPU_FEATURES`` is set (the user's choice is kept) or ``$NUMBA_ENABLE_AVX`` is 0;
``+prefer-256-bit`` (``NARROW``) in its place gives 256-bit code on any AVX-512 CPU. In a
process where numba created a compiled function before ``apply()``, the features change
nothing (the kernels run at the CPU's default width, with the same results).
"""

import os
import sys
from pathlib import Path

from odobench import CACHE_DIR

WIDE = "-prefer-256-bit"
NARROW = "+prefer-256-bit"  # appended instead of WIDE: 256-bit vectors on any AVX-512 CPU

_applied = False


def default_cache_dir() -> Path:
    """numba's cache directory unless ``$NUMBA_CACHE_DIR`` names one: ``numba/`` in the user's
    cache directory."""
    return CACHE_DIR / "numba"


def use_cache_dir() -> str:
    """Set numba's cache directory (``$NUMBA_CACHE_DIR``, kept where set, and numba's config if
    numba is imported and has none); returns it."""
    folder = os.environ.setdefault("NUMBA_CACHE_DIR", str(default_cache_dir()))
    if "numba" in sys.modules:  # numba read its environment on import: tell its config
        config = sys.modules["numba"].config
        if not config.CACHE_DIR:
            config.CACHE_DIR = folder
    return folder


def wide_features(host: dict[str, bool]) -> str | None:
    """numba's CPU feature string with 512-bit vectors preferred, from LLVM's host feature map
    ({"avx512f": True, ...}); None where the host has no AVX-512F."""
    if not host.get("avx512f"):
        return None
    listed = ",".join(f"{'+' if on else '-'}{name}" for name, on in sorted(host.items()))
    return f"{listed},{WIDE}"


def prefer_wide_vectors() -> str | None:
    """Set numba's CPU features to prefer 512-bit vectors (``$NUMBA_CPU_FEATURES`` and, if
    numba is imported, its config); returns the string set, or None where nothing is changed
    (no AVX-512F, no llvmlite, or the user set the features or disabled AVX)."""
    if "NUMBA_CPU_FEATURES" in os.environ or os.environ.get("NUMBA_ENABLE_AVX") == "0":
        return None
    try:
        import llvmlite.binding as llvm

        host = dict(llvm.get_host_cpu_features())
    except (ImportError, RuntimeError):
        return None
    features = wide_features(host)
    if features is None:
        return None
    os.environ["NUMBA_CPU_FEATURES"] = features
    if "numba" in sys.modules:  # numba read its environment on import: tell its config
        sys.modules["numba"].config.CPU_FEATURES = features
    return features


def apply() -> None:
    """Both settings, once per process: call it before a module's first ``@numba.njit``."""
    global _applied
    if _applied:
        return
    _applied = True
    use_cache_dir()
    prefer_wide_vectors()
