"""512-bit vectors for the compiled kernels on CPUs with AVX-512.

LLVM's x86 tuning for Intel's AVX-512 cores (Skylake-X to Sapphire Rapids) prefers 256-bit
vectors (on the older ones the wide units lowered the clock); numba passes that choice on. The
UKF's loops over lanes are compute-bound, and on a 2-core AVX-512 Xeon they ran 23 % faster at
N = 1024 with 512-bit vectors (BENCHMARKS.md). LLVM's tuning for AMD's Zen 4 has no such
preference: there the kernels are 512-bit already and this changes nothing. The results are the
same to the last bit: every lane does the same IEEE operations whatever the vector width
(contraction into FMAs is the only floating-point flag, and no sum is reassociated across
lanes), which a tune iteration's 1280 filters confirm, the lost and diverged ones included. So
where the host has AVX-512F, numba's CPU features get LLVM's tuning flag ``-prefer-256-bit``
(``WIDE``) appended, unless ``$NUMBA_CPU_FEATURES`` is set (the user's choice is kept) or
``$NUMBA_ENABLE_AVX`` is 0; ``+prefer-256-bit`` (``NARROW``) in its place gives 256-bit code on
any AVX-512 CPU.

It must run before numba compiles or loads its first function in the process: numba reads the
features when it sets up its code generator. ``odobench`` calls it on import; in a process
where numba compiled something earlier it changes nothing (the kernels run at the CPU's default
width, with the same results).
"""

import os
import sys

WIDE = "-prefer-256-bit"
NARROW = "+prefer-256-bit"  # appended instead of WIDE: 256-bit vectors on any AVX-512 CPU


def wide_features(host: dict[str, bool]) -> str | None:
    """numba's CPU feature string with 512-bit vectors preferred, from LLVM's host feature map
    ({"avx512f": True, ...}); None where the host has no AVX-512F."""
    if not host.get("avx512f"):
        return None
    listed = ",".join(f"{'+' if on else '-'}{name}" for name, on in sorted(host.items()))
    return f"{listed},{WIDE}"


def prefer_wide_vectors() -> str | None:
    """Set numba's CPU features to prefer 512-bit vectors (``$NUMBA_CPU_FEATURES`` and, if
    numba is imported already, its config); returns the string set, or None where nothing is
    changed (no AVX-512F, no llvmlite, or the user set the features or disabled AVX)."""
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
    if "numba" in sys.modules:  # numba read its environment before this: tell its config
        sys.modules["numba"].config.CPU_FEATURES = features
    return features
