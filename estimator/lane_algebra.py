"""The UKF kernel's dense linear algebra on C lanes, written out.

Every function here is a loop nest over rows, columns and sums (its docstring gives it) with
the lanes innermost, the layout of ``estimator.ukf``: arrays are flat, (row · C + lane). Written
as loops, with a ``tmp`` row of C lanes carrying each sum, they are a large share of the
kernel's time: every term of a sum loads and stores ``tmp``, and LLVM unrolls the 64-lane
copy loops into scalar moves it cannot vectorize (it cannot tell numba's arrays apart). So a
generator writes each nest out at import: every row, column and packed index becomes a
constant, the only loop left runs over the lanes (LLVM vectorizes it), and the sums run in
registers (but for the covariance update of ``correct``, whose 55 × 9 written-out terms cost most
of its compile: there the sum over the measurements is a constant loop, which LLVM unrolls).
The generated code performs the same IEEE operations in the same order as the
loops (the same multiply-adds to contract), so its results are the same to the last bit;
tests/estimator/test_lane_algebra.py runs each against its loops.

Packed lower triangles: entry (r, c), r ≥ c, is row r (r + 1) / 2 + c.
"""

import linecache
import math

import numba
import numpy as np

from odobench.estimator import compile_settings, model
from odobench.estimator.fastmath import FLAGS
from odobench.estimator.sigma_points import DIRECTION_VARIANCE_FLOOR, FLOORED, weights

compile_settings.apply()  # before the first @numba.njit: numba reads its settings there

# Lanes per chunk, a compile-time constant: every array is flat, indexed (component · C + lane),
# so LLVM sees constant distances between rows and vectorizes without runtime alias checks.
C = 64  # ~1 MiB of the kernel's working set
N = model.N_STATE
M = model.N_MEAS
ML = 4  # the wheel speeds: the measurement rows propagated through the sigma points
FLOOR_FROM = FLOORED.start  # the square root floors the variances of β and the ε from here on
assert FLOORED.stop == N
WC1 = float(weights(N)[1][1])  # the covariance weight of every point off the centre


def packed(r: int, c: int) -> int:
    """Row of entry (r, c) of a packed lower triangle (either order)."""
    r, c = max(r, c), min(r, c)
    return r * (r + 1) // 2 + c


def _read_state(m: int) -> int:
    """The state that measurement row m ≥ ML reads (eq. 2): ω for the yaw rate, ε_i after it."""
    return model.OMEGA if m == ML else m + 1


def _compile(name: str, args: str, body: list[str], doc: str):
    """njit (linked into the kernel) the function ``name(args)`` with the generated body; its
    source is registered with linecache, so tracebacks and numba's messages can show it."""
    source = f"def {name}({args}):\n    {doc!r}\n" + "".join(f"    {line}\n" for line in body)
    filename = f"<odobench.estimator.lane_algebra.{name}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    scope = {"math": math, "np": np, "C": C}
    exec(compile(source, filename, "exec"), scope)
    return numba.njit(error_model="numpy", fastmath=FLAGS)(scope[name])


def _pivot(lines: list[str], value: str, piv: str) -> None:
    """A factor's diagonal entry: ``value`` must be > 0 and finite; else the lane is not ok
    and the pivot is 1 (its factor is garbage, but finite)."""
    lines += [
        f"good = ({value} > 0.0) & ({value} < np.inf)",
        "fine = fine & good",
        f"{piv} = math.sqrt({value}) if good else 1.0",
    ]


def _upper_factor_source() -> list[str]:
    # scale · A goes to out first, in a loop of its own: rounded there, as in the loops; in one
    # expression with the first product of a sum, LLVM would fuse either into the FMA
    body = [f"for r in range({N * (N + 1) // 2 * C}):", "    out[r] = a[r] * scale"]
    body += ["for i in range(C):", "    fine = ok[i]"]
    lines: list[str] = []
    for j in reversed(range(N)):
        lines.append(f"t = out[{packed(j, j) * C} + i]")
        if j >= FLOOR_FROM:
            lines.append("t = floor * scale if floor * scale > t else t")
        lines += [f"t -= u{j}_{k} * u{j}_{k}" for k in range(j + 1, N)]
        _pivot(lines, "t", f"u{j}_{j}")
        lines += [f"out[{packed(j, j) * C} + i] = u{j}_{j}", f"inv = 1.0 / u{j}_{j}"]
        for r in range(j):
            lines.append(f"t = out[{packed(j, r) * C} + i]")
            lines += [f"t -= u{r}_{k} * u{j}_{k}" for k in range(j + 1, N)]
            lines += [f"u{r}_{j} = t * inv", f"out[{packed(j, r) * C} + i] = u{r}_{j}"]
    return body + [f"    {line}" for line in lines] + ["    ok[i] = fine"]


upper_factor = _compile(
    "upper_factor",
    "a, out, scale, floor, ok",
    _upper_factor_source(),
    """Lane-wise upper triangular U, U Uᵀ = scale · A (A packed lower, N (N + 1) / 2 rows of C
    lanes), as ``sigma_points.regularized_sqrt``: U[r, k] (r ≤ k) goes to out's packed
    position (k, r), so column k of U is out's row k, entries 0 … k. The diagonal entries of
    β and the ε are floored at floor · scale first. A lane whose pivot is not > 0 gets
    ok = False. The loops: for j = N − 1 … 0: t = scale · A[j, j] (floored), t −= U[j, k]²
    for k = j + 1 … N − 1, U[j, j] = √t, inv = 1 / U[j, j]; then for r < j:
    t = scale · A[j, r], t −= U[r, k] U[j, k] for k = j + 1 … N − 1, U[r, j] = t · inv.""",
)


def _cholesky_source() -> list[str]:
    lines: list[str] = []
    for j in range(M):
        lines.append(f"t = a[{packed(j, j) * C} + i]")
        lines += [f"t -= l{j}_{k} * l{j}_{k}" for k in range(j)]
        _pivot(lines, "t", f"l{j}_{j}")
        lines += [
            f"out[{packed(j, j) * C} + i] = l{j}_{j}",
            f"d{j} = 1.0 / l{j}_{j}",
            f"dinv[{j * C} + i] = d{j}",
        ]
        for r in range(j + 1, M):
            lines.append(f"t = a[{packed(r, j) * C} + i]")
            lines += [f"t -= l{r}_{k} * l{j}_{k}" for k in range(j)]
            lines += [f"l{r}_{j} = t * d{j}", f"out[{packed(r, j) * C} + i] = l{r}_{j}"]
    return (
        ["for i in range(C):", "    fine = ok[i]"]
        + [f"    {x}" for x in lines]
        + ["    ok[i] = fine"]
    )


cholesky = _compile(
    "cholesky",
    "a, out, dinv, ok",
    _cholesky_source(),
    """Lane-wise Cholesky S = L Lᵀ of the innovation covariance (packed lower, M (M + 1) / 2
    rows of C lanes) into ``out``, the reciprocals of L's diagonal into dinv (M, C). A lane
    whose pivot is not > 0 gets ok = False. The loops: for j = 0 … M − 1: t = S[j, j],
    t −= L[j, k]² for k < j, L[j, j] = √t, dinv_j = 1 / L[j, j]; then for r > j:
    t = S[r, j], t −= L[r, k] L[j, k] for k < j, L[r, j] = t · dinv_j.""",
)


def _whiten_source() -> list[str]:
    lines: list[str] = []
    for m in range(M):
        lines.append(f"t = pxz[o + {m * C} + i]")
        lines += [f"t -= schol[{packed(m, k) * C} + i] * w{k}" for k in range(m)]
        lines += [f"w{m} = t * dinv[{m * C} + i]", f"u[o + {m * C} + i] = w{m}"]
    return [f"for a in range({N}):", f"    o = a * {M * C}", "    for i in range(C):"] + [
        f"        {x}" for x in lines
    ]


whiten = _compile(
    "whiten",
    "pxz, schol, dinv, u",
    _whiten_source(),
    """U = Pxz L⁻ᵀ (N, M, C) for S = L Lᵀ: forward substitution L u_a = pxz_a per state row
    (dinv: the reciprocals of L's diagonal). The loops: for each state a, for m = 0 … M − 1:
    t = Pxz[a, m], t −= L[m, k] U[a, k] for k < m, U[a, m] = t · dinv_m.

    With it K = U L⁻¹, K (z − ẑ) = U (L⁻¹ (z − ẑ)) and K S Kᵀ = U Uᵀ: no inverse, no back
    substitution.""",
)


def _correct_source() -> list[str]:
    lines = ["for i in range(C):"]
    for m in range(M):
        lines.append(f"    t = z[{m * C} + i] - zm[{m * C} + i]")
        lines += [f"    t -= schol[{packed(m, k) * C} + i] * y{k}" for k in range(m)]
        lines += [f"    y{m} = t * dinv[{m * C} + i]", f"    y[{m * C} + i] = y{m}"]
    lines += [
        f"for a in range({N}):",
        "    for i in range(C):",
        "        acc = xm[a * C + i]",
        f"        for m in range({M}):",
        f"            acc += u[(a * {M} + m) * C + i] * y[m * C + i]",
        "        x[a * C + i] = acc",
    ]
    # P's update as loops: written out (55 × 9 lines) it took 5 of the function's 6 s of
    # compile, at no cost in throughput (LLVM unrolls the constant m loop into the same
    # multiply-adds)
    lines += [
        f"for a in range({N}):",
        "    for b in range(a + 1):",
        "        ab = (a * (a + 1) // 2 + b) * C",
        "        for i in range(C):",
        "            acc = p[ab + i]",
        f"            for m in range({M}):",
        f"                acc -= u[(a * {M} + m) * C + i] * u[(b * {M} + m) * C + i]",
        "            p[ab + i] = acc",
    ]
    return lines


correct = _compile(
    "correct",
    "xm, u, schol, dinv, z, zm, x, p, y",
    _correct_source(),
    """x = xm + U L⁻¹ (z − ẑ), P −= U Uᵀ (U from ``whiten``, L the innovation covariance's
    factor, dinv its diagonal's reciprocals); y (M, C) gets L⁻¹ (z − ẑ). The loops: for
    m = 0 … M − 1: t = z_m − ẑ_m, t −= L[m, k] y_k for k < m, y_m = t · dinv_m; x_a = xm_a
    + Σ_m U[a, m] y_m; P[a, b] −= U[a, m] U[b, m] for m = 0 … M − 1, in that order.""",
)


def _cross_covariance_source() -> list[str]:
    lines = [f"for m in range({ML}):", "    for i in range(C):"]
    for k in range(3, N):
        p, n = (1 + k) * ML, (1 + N + k) * ML
        lines.append(f"        d{k} = dz[({p} + m) * C + i] - dz[({n} + m) * C + i]")
    for a in range(N):
        lines.append("        acc = 0.0")
        lines += [
            f"        acc += chol[{packed(k, a) * C} + i] * d{k}" for k in range(max(a, 3), N)
        ]
        lines.append(f"        pxz[({a * M} + m) * C + i] = {WC1!r} * acc")
    return lines


cross_covariance = _compile(
    "cross_covariance",
    "chol, dz, pxz",
    _cross_covariance_source(),
    """The wheel-speed columns of Pxz (N, M, C; columns 0 … ML − 1) from the resampled points,
    whose state deviations are ±(columns of U): Pxz = WC Σ_k U_k (ΔZ_{1+k} − ΔZ_{1+N+k})ᵀ
    (chol: ``upper_factor``; dz (NS, ML, C), read only). Columns 0–2 predict the centre's
    measurement (their differences are 0). The loops: acc = 0, acc += U[a, k] · d_k for
    k = 3 … N − 1 (U[a, k] = 0 for k < a: those terms add +0 to +0 and are left out),
    Pxz[a, m] = WC · acc.""",
)


def _linear_rows_source() -> list[str]:
    # one lane loop per destination: with zm, pxz and szz written in one loop LLVM needs more
    # runtime alias checks than it makes and leaves the loop scalar ("too many memory checks");
    # the loops run in the order of the writes they depend on (szz reads pxz's new columns)
    means = ["for i in range(C):"]
    cross = ["for i in range(C):"]
    inner = ["for i in range(C):"]
    for m in range(ML, M):
        s = _read_state(m)
        means.append(f"    zm[{m * C} + i] = xm[{s * C} + i]")
        for a in range(N):
            value = f"p[{packed(a, s) * C} + i]"
            if a == s and s >= FLOOR_FROM:
                floor = repr(DIRECTION_VARIANCE_FLOOR)
                value = f"{floor} if {floor} > {value} else {value}"
            cross.append(f"    pxz[{(a * M + m) * C} + i] = {value}")
        for b in range(m + 1):
            inner.append(f"    szz[{(packed(m, b)) * C} + i] = pxz[{(s * M + b) * C} + i]")
        inner.append(f"    szz[{packed(m, m) * C} + i] += noise[{m * C} + i]")
    return means + cross + inner


linear_rows = _compile(
    "linear_rows",
    "xm, p, noise, zm, szz, pxz",
    _linear_rows_source(),
    """The moments of the measurements that read a state s directly (rows ML … M − 1, eq. 2):
    their mean is x⁻_s, their cross-covariance with the state P̃[:, s], and their covariance
    with row b Pxz[s, b] (+ R on the diagonal), where P̃ is the predicted P (packed) with the
    square root's floor on the β, ε variances (U Uᵀ = SCALE · P̃). This is what the sums over
    the sigma points give in exact arithmetic (their ±U_k deviations cancel in the mean and
    weigh 2 · WC · SCALE = 1 in the covariances); here it costs copies instead of sums, and the
    wheel-speed columns of Pxz (``cross_covariance``) must be in place.""",
)
