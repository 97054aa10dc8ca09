"""sin/cos and atan written out for numba, so that loops over filters vectorize.

numba's math.sin and math.atan2 call libm per element (no SIMD: PyPI's llvmlite carries no
SVML). These branch-free versions are small enough for LLVM to inline into a loop over
filters, which it then compiles to AVX-512/AVX2 vector code. Accuracy: within 2 ulp of libm
for |x| < 10⁵ rad (tests check 1e-15), from fdlibm's kernel polynomials and Cephes' atan.
"""

import math

import numba

from odobench.estimator import compile_settings

compile_settings.apply()  # before the first @numba.njit: numba reads its settings there

# Only contraction into fused multiply-adds: it is the same in vector and scalar code, so a
# filter's result does not depend on its lane; no reassociation, no finite-math assumptions.
FLAGS = {"contract"}

# Cody–Waite split of π/2 (fdlibm pio2_1, pio2_2, pio2_3)
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
_TWO_OVER_PI = 6.36619772367581382433e-01
# fdlibm __kernel_sin / __kernel_cos
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
# Cephes atan
_P0, _P1, _P2 = (
    -8.750608600031904122785e-01,
    -1.615753718733365076637e01,
    -7.500855792314704667340e01,
)
_P3, _P4 = -1.228866684490136173410e02, -6.485021904942025371773e01
_Q0, _Q1, _Q2 = 2.485846490142306297962e01, 1.650270098316988542046e02, 4.328810604912902668951e02
_Q3, _Q4 = 4.853903996359136964868e02, 1.945506571482613964425e02
_T3P8 = 2.41421356237309504880
_MOREBITS = 6.123233995736765886130e-17
_PIO2 = 1.57079632679489661923
_PIO4 = 7.85398163397448309616e-01
_PI = 3.14159265358979323846


@numba.njit(cache=True, error_model="numpy", fastmath=FLAGS)
def sincos(x):
    """(sin x, cos x) for one float."""
    j = math.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - j * _PIO2_1) - j * _PIO2_2) - j * _PIO2_3
    z = r * r
    s = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    c = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    quadrant = j - 4.0 * math.floor(j * 0.25)  # j mod 4 in floats: no integer ops to vectorize
    odd = quadrant == 1.0 or quadrant == 3.0
    sn = c if odd else s
    cs = s if odd else c
    sn = -sn if quadrant >= 2.0 else sn
    cs = -cs if (quadrant == 1.0 or quadrant == 2.0) else cs
    return sn, cs


@numba.njit(cache=True, error_model="numpy", fastmath=FLAGS)
def atan(x):
    """arctan x for one float (±inf give ±π/2)."""
    a = abs(x)
    big = a > _T3P8
    mid = (a > 0.66) and not big
    t = -1.0 / a if big else ((a - 1.0) / (a + 1.0) if mid else a)
    base = _PIO2 if big else (_PIO4 if mid else 0.0)
    extra = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    z = t * t
    p = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    qq = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    y = base + (t * (z * p / qq) + t + extra)
    return -y if x < 0.0 else y


@numba.njit(cache=True, error_model="numpy", fastmath=FLAGS)
def atan_quotient(an, ad):
    """arctan(an / ad) for an, ad ≥ 0 (ad = 0: π/2), in parts (head, t, num, den) with
    arctan = head + t + t · num / den: Cephes' range reduction picks the quotient t from an
    and ad with one division, so a caller can merge the last one into its own."""
    big = an > _T3P8 * ad
    mid = (an > 0.66 * ad) and not big
    tn = -ad if big else (an - ad if mid else an)
    td = an if big else (an + ad if mid else ad)
    t = tn / td
    base = _PIO2 if big else (_PIO4 if mid else 0.0)
    extra = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    z = t * t
    p = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    qq = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    return base + extra, t, z * p, qq


@numba.njit(cache=True, error_model="numpy", fastmath=FLAGS)
def atan2(y, x):
    """arctan2(y, x) for one pair of floats, as numpy's (atan2(0, 0) = 0); two divisions."""
    ax, ay = abs(x), abs(y)
    head, t, num, den = atan_quotient(ay, ax)
    t = (head + (t * (num / den) + t)) if ay != 0.0 else 0.0
    t = _PI - t if x < 0.0 else t
    return -t if (y < 0.0 or (y == 0.0 and 1.0 / y < 0.0)) else t
