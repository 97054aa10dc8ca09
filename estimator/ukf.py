"""The batched UKF: N independent filters stepped together in one compiled kernel.

The arithmetic is that of ``estimator.reference`` (and so of filterpy 2.0 with the model of
``estimator.model``); the layout is built for throughput:

- filters are processed on ``C`` lanes per thread; every array is (component, lane), flat, so
  the innermost loops run over lanes and LLVM vectorizes them (the transcendentals come from
  ``estimator.fastmath``, which vectorize, not libm); the lanes' working set (~1 MiB) stays in
  L2 for the whole time loop; threads run in parallel, each on its share of the filters (the
  kernel releases the GIL; see ``_filter_all`` for why not ``prange``);
- covariances are stored as packed lower triangles (55 and 45 numbers); the factorizations,
  the solves and the update are written out with constant indices and their sums in
  registers (``estimator.lane_algebra``), as are the moments' copies of the linear rows;
- what is linear is not summed over the 21 sigma points: the yaw-rate and steering
  measurements read ω and ε directly (eq. 2), and v, ω pass eq. 1 unchanged, so their means,
  covariances and cross-covariances come from the covariance itself (``linear_rows``,
  ``_process_moments``) — the same numbers in exact arithmetic, other last bits than the sums
  (filterpy and the reference agree to 1e-8; tests/estimator/test_ukf.py checks the filter's states,
  NIS and NEES against the reference step by step, floored direction variances included);
- every filter has its own Q and R and reads its measurements through ``rows``, so
  P particles × R repetitions share R measurement series without copies;
- a filter whose covariance stops being positive definite, or whose state or measurement is not
  finite, is marked diverged at that step; its lane is reset to a harmless state and its
  remaining outputs stay NaN, while the other lanes are computed exactly as alone (lanes never
  mix, and the only floating-point flag used — FMA contraction — is the same in vector and
  scalar code); a lane whose filter ends (diverged, lost, or at its series' end) takes the
  next filter waiting, so a chunk computes no parked filter while others wait;
- poses are written only at requested sample indices (e.g. a travelled-distance grid), so
  memory is O(filters × grid), not O(filters × samples).
"""

import fcntl
import hashlib
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from odobench import conventions
from odobench.errors import OdobenchError
from odobench.estimator import compile_settings, fastmath, lane_algebra, model, sigma_points
from odobench.estimator.fastmath import FLAGS, atan2, atan_quotient, sincos
from odobench.estimator.lane_algebra import (
    ML,
    C,
    M,
    N,
    cholesky,
    correct,
    cross_covariance,
    linear_rows,
    upper_factor,
    whiten,
)
from odobench.estimator.sigma_points import DIRECTION_VARIANCE_FLOOR, weights

compile_settings.apply()  # before the first @numba.njit: numba reads its settings there

# C lanes per chunk (lane_algebra). Eq. 2's wheel speeds (rows 0–ML − 1) are the only
# measurements nonlinear in the state; rows ML … M − 1 read ω and ε_0…3 directly, so their
# moments are the predicted state's (``linear_rows``) and only the wheel speeds are propagated
# through the sigma points.
NS = 2 * N + 1
NP = N * (N + 1) // 2
MP = M * (M + 1) // 2
WM, WC, SCALE = weights(N)
assert np.all(WC[1:] == WC[1]) and np.all(WM[1:] == WC[1])  # Merwe: one weight off the centre
MU_WEIGHT = WC.sum() - 2.0  # of μ μᵀ in _moments
HALF_PI = math.pi / 2
INV_PI = 1.0 / math.pi
BETA_LO, BETA_HI = model.BETA_GAP
BETA_ROW = model.BETA
JIT = dict(cache=True, error_model="numpy", fastmath=FLAGS)
# numba inlines these into their callers (its IR-level inlining, the most expensive part of a
# compile): helpers called per lane inside a lane loop, whose call LLVM's inliner would keep
# (the loop then stays scalar: −15 % of the kernel's throughput for _turn_held and
# _rigid_direction), and those whose constant arguments fix their loops' bounds. The rest —
# the step's stages, the scalar per-filter code and fastmath — are compiled each on its own
# and linked into ``_filter_chunk``, where LLVM inlines what it chooses: a cold compile of
# about 27 s and 0.3 GB instead of 2 min and 2 GB with everything inlined by numba, at 0.98×
# its throughput (BENCHMARKS.md).
INLINED = dict(inline="always", **JIT)


def kernel_folder() -> Path:
    """Where numba keeps this module's compiled kernels: below ``numba.config.CACHE_DIR``
    (``$NUMBA_CACHE_DIR``; ``compile_settings`` defaults it to the user's cache directory),
    in a folder named
    after the source folder and the SHA-1 of its path, as numba names it; ``__pycache__``
    beside the source where no cache directory is set."""
    here = os.path.dirname(os.path.abspath(__file__))  # as numba's cache locators compute it
    if not numba.config.CACHE_DIR:
        return Path(here) / "__pycache__"
    sub = f"{os.path.basename(here)}_{hashlib.sha1(here.encode()).hexdigest()}"
    return Path(numba.config.CACHE_DIR) / sub


def drop_stale_kernels(folder: Path | None = None) -> None:
    """Delete this module's cached kernels in ``folder`` (default ``kernel_folder()``) if they
    were compiled from other sources, and stamp the folder with the current ones.

    numba's on-disk cache checks only this file's timestamp, but the kernels also freeze the
    constants and inlined functions of the modules below: when those change, the cached
    kernels must compile anew. A stamp file names the modules' hash; a folder without the
    current stamp loses its ``ukf.*`` index and data files (other modules' are kept) and gets
    the stamp. A new folder is created and stamped at once: what numba writes there is
    compiled from these sources. ``run_filters`` (and so ``compile_kernel``) runs it on the
    default folder once per process, before the kernel is first loaded; importing this module
    deletes nothing."""
    folder = kernel_folder() if folder is None else folder
    deps = hashlib.sha256()
    for module in (model, fastmath, sigma_points, lane_algebra, conventions):
        deps.update(Path(module.__file__).read_bytes())
    stamp = folder / f"ukf.deps-{deps.hexdigest()[:16]}.stamp"
    if stamp.exists():
        return
    if not folder.is_dir():
        if folder.name == "__pycache__":
            return  # numba creates it with the first kernel; nothing is stale there yet
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError:
            return  # not writable: numba falls back to another folder
    try:
        for old in (
            *folder.glob("ukf.*.nbi"),
            *folder.glob("ukf.*.nbc"),
            *folder.glob("ukf.deps-*"),
        ):
            old.unlink(missing_ok=True)
        stamp.touch()
    except OSError:
        pass  # a read-only folder: numba cannot write there either


_stale_kernels_dropped = False


def _drop_stale_kernels_once() -> None:
    """``drop_stale_kernels()`` the first time this process is about to run the kernel."""
    global _stale_kernels_dropped
    if not _stale_kernels_dropped:
        drop_stale_kernels()
        _stale_kernels_dropped = True


# Python's max and min are calls that keep LLVM from vectorizing a loop over lanes; these
# selects return what they return (the first argument unless the second is larger / smaller).
@numba.njit(**JIT)
def _max(a, b):
    return b if b > a else a


@numba.njit(**JIT)
def _min(a, b):
    return b if b < a else a


@numba.njit(**JIT)
def _wrap_half_pi(a):
    return a - math.pi * math.floor(a * INV_PI + 0.5)  # a multiplication: no divider


@numba.njit(**INLINED)
def _rigid_direction(s0, s1, s2, s3, c0, c1, c2, c3, g, i):
    """φ (rad, mod π) and the eigenvalue gap of f_β from the wheel directions' sin/cos of
    lane i; g (8, C) = the lanes' (rx0..rx3, ry0..ry3)."""
    m0 = g[i] * c0 + g[4 * C + i] * s0
    m1 = g[C + i] * c1 + g[5 * C + i] * s1
    m2 = g[2 * C + i] * c2 + g[6 * C + i] * s2
    m3 = g[3 * C + i] * c3 + g[7 * C + i] * s3
    mm = m0 * m0 + m1 * m1 + m2 * m2 + m3 * m3 + model.MM_FLOOR
    amx = s0 * m0 + s1 * m1 + s2 * m2 + s3 * m3
    amy = -(c0 * m0 + c1 * m1 + c2 * m2 + c3 * m3)
    # model.rigid_direction's a, b, d times mᵀm > 0: the angle and the gap do not change
    a = (s0 * s0 + s1 * s1 + s2 * s2 + s3 * s3) * mm - amx * amx
    b = -(s0 * c0 + s1 * c1 + s2 * c2 + s3 * c3) * mm - amx * amy
    d = (c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3) * mm - amy * amy
    phi = 0.5 * atan2(2.0 * b, a - d) + HALF_PI
    gap = math.sqrt((a - d) * (a - d) + 4.0 * b * b) / (a + d)
    return phi, gap


@numba.njit(**JIT)
def _shares(z, gap, wb, we):
    """model.hold_shares for every lane from its measurement z (M, C) and f_β's eigenvalue gap
    (C,) at the centre's directions (``_centre_trig``): wb (C,) the share of β, we (C,) the
    encoder gate of ε (each sigma point's own contact speed scales it further)."""
    h2 = model.HOLD_SPEED * model.HOLD_SPEED
    for i in range(C):
        zw = _max(_max(abs(z[i]), abs(z[C + i])), _max(abs(z[2 * C + i]), abs(z[3 * C + i])))
        we[i] = zw * zw / (zw * zw + h2)
        u = _min(_max((gap[i] - BETA_LO) * (1.0 / (BETA_HI - BETA_LO)), 0.0), 1.0)
        wb[i] = u * u * (3.0 - 2.0 * u)


@numba.njit(**INLINED)
def _turn_held(previous, sp, cp, dir_x, dir_y, gate):
    """model.turn_towards for one angle with known sin/cos, by the point's own share
    |u|² / (|u|² + u₀²) of its contact-point velocity u = (dir_x, dir_y), times the encoder
    gate (model.process)."""
    sp2 = dir_x * dir_x + dir_y * dir_y
    cross = cp * dir_y - sp * dir_x
    dot = cp * dir_x + sp * dir_y
    # share · atan(cross / dot), share = sp2 / (sp2 + u₀²) · gate, with the atan's last
    # division and the share's merged into one
    head, t, num, den = atan_quotient(abs(cross), abs(dot))
    turned = gate * sp2 * ((head + t) * den + t * num) / ((sp2 + model.HOLD_SPEED**2) * den)
    negative = (cross < 0.0) != (dot < 0.0)
    step = (-turned if negative else turned) if cross != 0.0 else 0.0
    return previous + step


# Rows of a sigma point's direction terms in the scratch arrays of _process / _observe:
# sin ε (4), cos ε (4), sin β, cos β, φ (the f_β line of its ε).
SIN_E, COS_E, SIN_B, COS_B, PHI = 0, 4, 8, 9, 10
TRIG = 11


@numba.njit(**INLINED)
def _point(x, chol, k, sign, pt):
    """pt (N, C): sigma point x + sign · (column k of U) (chol: ``upper_factor``). Column k is
    non-zero in rows 0 … k only, and only those are written: pt's rows after k must hold x's
    (``_points_from``: the points are made in ascending k)."""
    col = chol[k * (k + 1) // 2 * C : (k + 1) * (k + 2) // 2 * C]  # a view: offsets ≥ 0
    for r in range(k + 1):
        for i in range(C):
            pt[r * C + i] = x[r * C + i] + sign * col[r * C + i]


@numba.njit(**INLINED)
def _points_from(x, pt):
    """pt = x: the rows that ``_point`` for ascending k leaves as they are."""
    for r in range(N * C):
        pt[r] = x[r]


@numba.njit(**JIT)
def _point_trig(pt, k, g, trig, with_phi):
    """trig (TRIG, C): the direction terms of the sigma point pt along U's column k, φ only
    ``with_phi`` (eq. 2 does not need it). Only the terms of the states up to k are computed:
    those after k the point shares with the centre, and trig must hold the centre's there
    (``_trig_from``: the points are made in ascending k, and a term once computed is computed
    for every later k)."""
    for w in range(4):
        if 6 + w <= k:
            for i in range(C):
                sn, cs = sincos(pt[(6 + w) * C + i])
                trig[(SIN_E + w) * C + i] = sn
                trig[(COS_E + w) * C + i] = cs
    if BETA_ROW <= k:
        for i in range(C):
            sb, cb = sincos(pt[BETA_ROW * C + i])
            trig[SIN_B * C + i] = sb
            trig[COS_B * C + i] = cb
    if with_phi and 6 <= k:
        for i in range(C):
            trig[PHI * C + i], _ = _rigid_direction(
                trig[SIN_E * C + i],
                trig[(SIN_E + 1) * C + i],
                trig[(SIN_E + 2) * C + i],
                trig[(SIN_E + 3) * C + i],
                trig[COS_E * C + i],
                trig[(COS_E + 1) * C + i],
                trig[(COS_E + 2) * C + i],
                trig[(COS_E + 3) * C + i],
                g,
                i,
            )


@numba.njit(**INLINED)
def _trig_from(centre, trig):
    """trig = centre: the terms that ``_point_trig`` for ascending k leaves as they are."""
    for r in range(TRIG * C):
        trig[r] = centre[r]


@numba.njit(**JIT)
def _process_point(pt, trig, out, g, dt, wb, we, branch):
    """model.process of the sigma point pt (N, C) into out (N, C), its direction terms given
    (trig); branch: the mean states (β's branch). Rows 3, 4 (v, ω: unchanged) are not
    written."""
    for i in range(C):
        rx0, rx1, rx2, rx3 = g[i], g[C + i], g[2 * C + i], g[3 * C + i]
        ry0, ry1, ry2, ry3 = g[4 * C + i], g[5 * C + i], g[6 * C + i], g[7 * C + i]
        px, py, th = pt[i], pt[C + i], pt[2 * C + i]
        v, w, b = pt[3 * C + i], pt[4 * C + i], pt[5 * C + i]
        e0, e1 = pt[6 * C + i], pt[7 * C + i]
        e2, e3 = pt[8 * C + i], pt[9 * C + i]
        s0, s1 = trig[SIN_E * C + i], trig[(SIN_E + 1) * C + i]
        s2, s3 = trig[(SIN_E + 2) * C + i], trig[(SIN_E + 3) * C + i]
        c0, c1 = trig[COS_E * C + i], trig[(COS_E + 1) * C + i]
        c2, c3 = trig[(COS_E + 2) * C + i], trig[(COS_E + 3) * C + i]
        sb, cb, phi = trig[SIN_B * C + i], trig[COS_B * C + i], trig[PHI * C + i]
        sh, ch = sincos(b + th + w * dt * 0.5)
        vs, vc = v * sb, v * cb
        out[i] = px + v * dt * ch
        out[C + i] = py + v * dt * sh
        out[2 * C + i] = th + w * dt
        bb = branch[5 * C + i]
        gate = we[i]
        out[5 * C + i] = b + wb[i] * (bb + _wrap_half_pi(phi - bb) - b)
        out[6 * C + i] = _turn_held(e0, s0, c0, vc - ry0 * w, vs + rx0 * w, gate)
        out[7 * C + i] = _turn_held(e1, s1, c1, vc - ry1 * w, vs + rx1 * w, gate)
        out[8 * C + i] = _turn_held(e2, s2, c2, vc - ry2 * w, vs + rx2 * w, gate)
        out[9 * C + i] = _turn_held(e3, s3, c3, vc - ry3 * w, vs + rx3 * w, gate)


@numba.njit(**JIT)
def _centre_trig(x, g, centre, gap, with_phi):
    """The direction terms (TRIG, C) of the centre point x, and (``with_phi``: for the
    propagation) φ and f_β's eigenvalue gap (C,); without, φ is left as it was (eq. 2 does
    not read it)."""
    for i in range(C):
        s0, c0 = sincos(x[6 * C + i])
        s1, c1 = sincos(x[7 * C + i])
        s2, c2 = sincos(x[8 * C + i])
        s3, c3 = sincos(x[9 * C + i])
        sb, cb = sincos(x[5 * C + i])
        centre[SIN_E * C + i], centre[(SIN_E + 1) * C + i] = s0, s1
        centre[(SIN_E + 2) * C + i], centre[(SIN_E + 3) * C + i] = s2, s3
        centre[COS_E * C + i], centre[(COS_E + 1) * C + i] = c0, c1
        centre[(COS_E + 2) * C + i], centre[(COS_E + 3) * C + i] = c2, c3
        centre[SIN_B * C + i], centre[COS_B * C + i] = sb, cb
    if with_phi:
        for i in range(C):
            centre[PHI * C + i], gap[i] = _rigid_direction(
                centre[SIN_E * C + i],
                centre[(SIN_E + 1) * C + i],
                centre[(SIN_E + 2) * C + i],
                centre[(SIN_E + 3) * C + i],
                centre[COS_E * C + i],
                centre[(COS_E + 1) * C + i],
                centre[(COS_E + 2) * C + i],
                centre[(COS_E + 3) * C + i],
                g,
                i,
            )


@numba.njit(**JIT)
def _process(x, chol, out, g, dt, wb, we, centre, trig, pt):
    """model.process of the sigma points x, x ± columns of U (chol: ``upper_factor``) for
    every lane into out (NS, N, C). U's column k leaves the states after k at the centre's
    values: the points along columns 0, 1 (x, y) and 2 (θ) differ from the centre's result in
    the pose alone, and the others recompute only the directions they change. centre: x's
    direction terms with φ (``_centre_trig``). v and ω pass unchanged (rows 3, 4 of eq. 1):
    those rows of out are not written (``_process_moments`` takes them from x)."""
    heading = trig  # sin, cos of the centre's heading, before trig is needed for the others
    _points_from(x, pt)
    for i in range(C):
        heading[i], heading[C + i] = sincos(x[5 * C + i] + x[2 * C + i] + x[4 * C + i] * dt * 0.5)
    _process_point(x, centre, out[: N * C], g, dt, wb, we, x)
    for k in range(3):
        for side in range(2):
            sign = 1.0 - 2.0 * side
            o = (1 + k + side * N) * N * C
            _point(x, chol, k, sign, pt)
            # nothing reads these rows (``_process_moments`` reads the pose points in the pose
            # rows alone), but without the copy LLVM compiles the loop below otherwise and the
            # poses change in their last bits: the copy fixes the kernel's numbers
            for s in range(BETA_ROW, N):
                for i in range(C):
                    out[o + s * C + i] = out[s * C + i]
            for i in range(C):
                th, v, w = pt[2 * C + i], pt[3 * C + i], pt[4 * C + i]
                if k < 2:  # the centre's heading
                    sh, ch = heading[i], heading[C + i]
                else:
                    sh, ch = sincos(pt[5 * C + i] + th + w * dt * 0.5)
                out[o + i] = pt[i] + v * dt * ch
                out[o + C + i] = pt[C + i] + v * dt * sh
                out[o + 2 * C + i] = th + w * dt
    _trig_from(centre, trig)  # heading's rows are read: trig is free now
    for k in range(3, N):
        for side in range(2):
            _point(x, chol, k, 1.0 - 2.0 * side, pt)
            _point_trig(pt, k, g, trig, True)
            o = (1 + k + side * N) * N * C
            _process_point(pt, trig, out[o : o + N * C], g, dt, wb, we, x)


@numba.njit(**JIT)
def _observe(x, chol, out, g, centre, trig, pt, gap):
    """The wheel speeds of model.observe (its first ML rows) at the sigma points x, x ± columns
    of U (chol: ``upper_factor``) for every lane into out (NS, ML, C); eq. 2 does not read
    the pose, so the points along U's columns 0–2 predict the centre's measurement: their
    rows of out are not written (``_moments`` and ``cross_covariance`` skip them; gap:
    unused scratch)."""
    _centre_trig(x, g, centre, gap, False)
    _observe_point(x, centre, out[: ML * C], g)
    _points_from(x, pt)
    _trig_from(centre, trig)
    for k in range(3, N):
        for side in range(2):
            q = (1 + k + side * N) * ML * C
            _point(x, chol, k, 1.0 - 2.0 * side, pt)
            _point_trig(pt, k, g, trig, False)
            _observe_point(pt, trig, out[q : q + ML * C], g)


@numba.njit(**JIT)
def _observe_point(pt, trig, out, g):
    """The wheel speeds of model.observe (ML, C) at the sigma point pt (N, C), its direction
    terms given."""
    for i in range(C):
        rx0, rx1, rx2, rx3 = g[i], g[C + i], g[2 * C + i], g[3 * C + i]
        ry0, ry1, ry2, ry3 = g[4 * C + i], g[5 * C + i], g[6 * C + i], g[7 * C + i]
        v, w = pt[3 * C + i], pt[4 * C + i]
        s0, s1 = trig[SIN_E * C + i], trig[(SIN_E + 1) * C + i]
        s2, s3 = trig[(SIN_E + 2) * C + i], trig[(SIN_E + 3) * C + i]
        c0, c1 = trig[COS_E * C + i], trig[(COS_E + 1) * C + i]
        c2, c3 = trig[(COS_E + 2) * C + i], trig[(COS_E + 3) * C + i]
        sb, cb = trig[SIN_B * C + i], trig[COS_B * C + i]
        out[i] = v * (c0 * cb + s0 * sb) + w * (rx0 * s0 - ry0 * c0)
        out[C + i] = v * (c1 * cb + s1 * sb) + w * (rx1 * s1 - ry1 * c1)
        out[2 * C + i] = v * (c2 * cb + s2 * sb) + w * (rx2 * s2 - ry2 * c2)
        out[3 * C + i] = v * (c3 * cb + s3 * sb) + w * (rx3 * s3 - ry3 * c3)


@numba.njit(**INLINED)
def _centre_deviations(pts, n, s, mean, first):
    """Row s of the sigma points pts (NS, n, C): D_j = pts_j − pts_0 in place for j ≥ 1, the
    centre's entry turned into μ = Σ_j WM_j D_j, and the mean pts_0 + μ into mean (the points
    after the centre weigh WM_j = WC_1). first: 0, or 3 where the points along U's columns
    0–2 equal the centre in row s: their D_j = +0 add nothing to the sum (it starts at +0, so
    it is never −0) and are neither summed nor written (nothing reads them). A constant at
    every call: the loops over points keep constant bounds (unrolled, the lane loop
    vectorizes)."""
    for i in range(C):
        centre = pts[s * C + i]
        acc = 0.0
        for side in range(2):  # the points in order: j = 1 … N, then N + 1 … 2N
            for k in range(first, N):
                j = 1 + k + side * N
                d = pts[(j * n + s) * C + i] - centre
                pts[(j * n + s) * C + i] = d
                acc += d
        mu = WC[1] * acc
        mean[s * C + i] = centre + mu
        pts[s * C + i] = mu


@numba.njit(**INLINED)
def _deviation_sum(pts, n, a, b, pose, out, ab):
    """out[ab] = WC_1 Σ_j D_aj D_bj + (Σ_j WC_j − 2) μ_a μ_b over the points along U's columns
    3 … N − 1, and along columns 0–2 as well in the ``pose`` block (those differ from the
    centre in the pose alone); rows a, b of pts (NS, n, C) after ``_centre_deviations``.
    Every loop over points has constant bounds: unrolled, so the lane loop vectorizes."""
    pa, pb = (1 + 3) * n * C + a * C, (1 + 3) * n * C + b * C
    ma, mb = (1 + N + 3) * n * C + a * C, (1 + N + 3) * n * C + b * C
    qa, qb = n * C + a * C, n * C + b * C
    ra, rb = (1 + N) * n * C + a * C, (1 + N) * n * C + b * C
    for i in range(C):
        acc = pts[pa + i] * pts[pb + i] + pts[ma + i] * pts[mb + i]
        for k in range(1, N - 3):
            d = k * n * C + i
            acc += pts[pa + d] * pts[pb + d] + pts[ma + d] * pts[mb + d]
        if pose:
            for k in range(3):
                d = k * n * C + i
                acc += pts[qa + d] * pts[qb + d] + pts[ra + d] * pts[rb + d]
        out[ab + i] = WC[1] * acc + MU_WEIGHT * pts[a * C + i] * pts[b * C + i]


@numba.njit(**JIT)
def _moments(pts, noise, mean, out):
    """Weighted mean (ML, C) and covariance (packed, + diag(noise)) of the predicted wheel
    speeds pts (NS, ML, C), taken about the centre point: with D_j = pts_j − pts_0,
    μ = Σ_j WM_j D_j, the mean is pts_0 + μ and the covariance Σ_j WC_j (D_j − μ)(D_j − μ)ᵀ
    = WC_1 Σ_{j≥1} D_j D_jᵀ + (Σ_j WC_j − 2) μ μᵀ; the points along U's columns 0–2 predict
    the centre's (D_j = 0): they are not read (``_observe`` does not write them). pts is left
    holding the D_j of the points along columns 3 … N − 1."""
    for s in range(ML):
        _centre_deviations(pts, ML, s, mean, 3)
    for a in range(ML):
        for b in range(a + 1):
            _deviation_sum(pts, ML, a, b, False, out, (a * (a + 1) // 2 + b) * C)
        aa = (a * (a + 1) // 2 + a) * C
        for i in range(C):
            out[aa + i] += noise[a * C + i]


@numba.njit(**INLINED)
def _passed_through(r):
    """State r passes eq. 1 unchanged (v and ω: random walks)."""
    return r == model.V or r == model.OMEGA


@numba.njit(**JIT)
def _process_moments(pts, x, prior, chol, noise, mean, out):
    """Weighted mean (N, C) and covariance (packed, + diag(noise)) of the propagated sigma
    points pts (NS, N, C) (``_process``), as ``_moments``: the points along U's columns 0–2
    equal the centre's outside the pose (D_j = 0 there), so they enter only the pose block.
    v and ω pass eq. 1 unchanged, so in exact arithmetic their mean is x's, their own block
    the prior's (U Uᵀ = SCALE · P there: the floor is on β, ε) and their covariance with a
    row c is WC_1 Σ_k U[r, k] (D_c,1+k − D_c,1+N+k), a cross-covariance (μ_r = 0): that is
    how they are computed, not summed over the 21 points. prior: P before the step, chol: its
    factor (``upper_factor``). pts is left holding the D_j (of every point in the pose rows, of
    the points along columns 3 … N − 1 in the others)."""
    for s in range(3):  # the pose: the points along columns 0–2 differ there
        _centre_deviations(pts, N, s, mean, 0)
    for s in range(3, N):
        if _passed_through(s):
            for i in range(C):
                mean[s * C + i] = x[s * C + i]
        else:
            _centre_deviations(pts, N, s, mean, 3)
    for a in range(N):
        for b in range(a + 1):
            ab = (a * (a + 1) // 2 + b) * C
            if _passed_through(a) and _passed_through(b):
                for i in range(C):
                    out[ab + i] = prior[ab + i]
            elif _passed_through(a) or _passed_through(b):
                r, c = (a, b) if _passed_through(a) else (b, a)
                for i in range(C):
                    acc = 0.0
                    for k in range(3, N):  # U[r, k] = 0 for k < r (constant bounds: unrolled)
                        u = chol[(k * (k + 1) // 2 + r) * C + i] if k >= r else 0.0
                        dp = pts[((1 + k) * N + c) * C + i]
                        acc += u * (dp - pts[((1 + N + k) * N + c) * C + i])
                    out[ab + i] = WC[1] * acc
            else:
                _deviation_sum(pts, N, a, b, a < 3, out, ab)
        aa = (a * (a + 1) // 2 + a) * C
        for i in range(C):
            out[aa + i] += noise[a * C + i]


@numba.njit(**JIT)
def _initial(meas, row, start, qt, rt, g, x, p, i):
    """model.initial_state / initial_covariance of lane i, which filters series ``row``."""
    z = meas[row, 0]
    sn = np.empty(4)
    cs = np.empty(4)
    for k in range(4):
        sn[k], cs[k] = sincos(z[5 + k])
    phi, _ = _rigid_direction(sn[0], sn[1], sn[2], sn[3], cs[0], cs[1], cs[2], cs[3], g, i)
    beta = _wrap_half_pi(phi)
    sb, cb = sincos(beta)
    w = z[4]
    num, den = 0.0, 0.0
    for k in range(4):
        a = cs[k] * cb + sn[k] * sb
        num += a * (z[k] - w * (g[k * C + i] * sn[k] - g[(4 + k) * C + i] * cs[k]))
        den += a * a
    pose = start[row]
    state = (pose[0], pose[1], pose[2], num / den, w, beta, z[5], z[6], z[7], z[8])
    diag = (
        qt[i],
        qt[C + i],
        qt[2 * C + i],
        rt[i] / 4 + model.START_SPEED_SD**2,
        rt[4 * C + i],
        rt[5 * C + i],
        rt[5 * C + i],
        rt[6 * C + i],
        rt[7 * C + i],
        rt[8 * C + i],
    )
    for ab in range(NP):
        p[ab * C + i] = 0.0
    for a in range(N):
        x[a * C + i] = state[a]
        p[(a * (a + 1) // 2 + a) * C + i] = diag[a]


@numba.njit(**JIT)
def _nis(y, out):
    """out (C,) = yᵀy of the whitened innovations y = L⁻¹ (z − ẑ) (M, C): the NIS."""
    for i in range(C):
        out[i] = 0.0
    for m in range(M):
        for i in range(C):
            out[i] += y[m * C + i] * y[m * C + i]


@numba.njit(**JIT)
def _nees(x, p, i, v, w, b):
    """NEES of lane i's (v, ω, β) against the truth (v, w, b), the truth taken on the branch of
    β̂ ((v, β) and (−v, β ± π) are one motion); P's 3 × 3 block solved by Cholesky."""
    k = math.floor((x[5 * C + i] - b) / math.pi + 0.5)
    sign = 1.0 - 2.0 * (k - 2.0 * math.floor(k / 2.0))
    e0 = x[3 * C + i] - sign * v
    e1 = x[4 * C + i] - w
    e2 = x[5 * C + i] - (b + k * math.pi)
    a00, a10, a11 = p[9 * C + i], p[13 * C + i], p[14 * C + i]
    a20, a21, a22 = p[18 * C + i], p[19 * C + i], p[20 * C + i]
    l00 = math.sqrt(a00)
    l10 = a10 / l00
    l11 = math.sqrt(a11 - l10 * l10)
    l20 = a20 / l00
    l21 = (a21 - l20 * l10) / l11
    l22 = math.sqrt(a22 - l20 * l20 - l21 * l21)
    y0 = e0 / l00
    y1 = (e1 - l10 * y0) / l11
    y2 = (e2 - l20 * y0 - l21 * y1) / l22
    return y0 * y0 + y1 * y1 + y2 * y2


@numba.njit(**JIT)
def _checks(x, x_old, p, z, dt, ok, finite, oob):
    """Per lane (C,): finite — ok and every state and variance finite; oob — model.out_of_bounds:
    the state leaves what its wheels and gyro allow. Branch-free, so that the loops over lanes
    vectorize (the lane loop after the step only reads the flags)."""
    for i in range(C):
        finite[i] = ok[i]
    for s in range(N):
        for i in range(C):
            finite[i] = finite[i] & (x[s * C + i] - x[s * C + i] == 0.0)
    for a in range(N):
        aa = (a * (a + 1) // 2 + a) * C
        for i in range(C):
            finite[i] = finite[i] & (p[aa + i] - p[aa + i] == 0.0)
    for i in range(C):
        zw = _max(_max(abs(z[i]), abs(z[C + i])), _max(abs(z[2 * C + i]), abs(z[3 * C + i])))
        speed = model.LOST_FACTOR * zw + model.LOST_SPEED
        rate = model.LOST_FACTOR * abs(z[4 * C + i]) + model.LOST_RATE
        dx, dy = x[i] - x_old[i], x[C + i] - x_old[C + i]
        jump = math.sqrt(dx * dx + dy * dy) > speed * dt + model.LOST_JUMP
        oob[i] = (abs(x[3 * C + i]) > speed) | (abs(x[4 * C + i]) > rate) | jump


@numba.njit(nogil=True, **JIT)
def _filter_chunk(
    meas,
    rows_all,
    lengths,
    q,
    r,
    start,
    record_at,
    geo,
    dt,
    filters,
    out,
    diverged_at,
    truth,
    stats,
):
    """Run the filters ``filters`` (indices into rows_all, q, r, in this order) over all their
    samples on C lanes; returns the filter-steps done. A lane whose filter ends (its series
    ends, or it is lost or diverges) takes the next filter at once, so no lane computes a
    parked filter while others wait; each lane counts its filter's own time (``off``: the
    step its filter started at), and a lane's arithmetic is its own, so a filter's numbers do
    not depend on its lane, its neighbours or when it starts. geo: (S, 8) each series'
    wheel positions (rx0..rx3, ry0..ry3, m), copied onto the lane with its filter. truth:
    (S, T, 3) true (v, ω, β), or (0, 0, 3) for none; stats (5, N): lost_at, NIS sum, NIS
    count, NEES sum, NEES count (written for these filters)."""
    x, xm, x_old = np.empty(N * C), np.empty(N * C), np.empty(N * C)
    p, p_old, chol = np.empty(NP * C), np.empty(NP * C), np.empty(NP * C)
    prop, centre, trig = np.empty(NS * N * C), np.empty(TRIG * C), np.empty(TRIG * C)
    pt = np.empty(N * C)
    zs, zm, z = np.empty(NS * ML * C), np.empty(M * C), np.empty(M * C)
    szz, schol = np.empty(MP * C), np.empty(MP * C)
    pxz, gain, y = np.empty(N * M * C), np.empty(N * M * C), np.empty(M * C)
    qt, qs, rt = np.ones(N * C), np.ones(N * C), np.ones(M * C)
    wb, we, gap = np.empty(C), np.empty(4 * C), np.empty(C)
    g = np.empty(8 * C)  # the lanes' wheel positions
    for j in range(8):
        for i in range(C):
            g[j * C + i] = geo[0, j]  # empty lanes: a harmless geometry
    ok, active, alive = np.ones(C, np.bool_), np.zeros(C, np.bool_), np.zeros(C, np.bool_)
    finite, oob = np.zeros(C, np.bool_), np.zeros(C, np.bool_)
    dinv = np.empty(M * C)
    next_g = np.zeros(C, np.int64)
    nis, strikes = np.empty(C), np.zeros(C, np.int64)
    has_truth = truth.shape[0] > 0
    samples, n_samples = meas.reshape(meas.size), meas.shape[1]  # a view: meas is C-contiguous
    n_record = record_at.shape[1]
    rows = np.zeros(C, np.int64)  # an empty lane reads series 0 and stays inactive
    length = np.zeros(C, np.int64)
    lane = np.full(C, -1, np.int64)  # the filter on each lane, −1 for none
    off = np.zeros(C, np.int64)
    x[:] = 0.0
    p[:] = 0.0
    for a in range(N):
        for i in range(C):
            p[(a * (a + 1) // 2 + a) * C + i] = 1e-2  # empty lanes: a harmless state
    loaded = 0
    steps = 0
    t = 0
    while True:
        # lanes whose filter has ended (or that have none) take the next ones; a filter
        # starts on its first sample at this step (its time 0), its first update comes next
        for i in range(C):
            while loaded < filters.size and (
                lane[i] < 0 or not alive[i] or t - off[i] >= length[i] - 1
            ):
                f = filters[loaded]
                loaded += 1
                lane[i], off[i] = f, t
                rows[i] = rows_all[f]
                length[i] = lengths[rows[i]]
                alive[i] = True
                next_g[i] = 0
                strikes[i] = 0
                for s in range(N):
                    qt[s * C + i] = q[f, s]
                    qs[s * C + i] = q[f, s]
                for s in range(M):
                    rt[s * C + i] = r[f, s]
                for j in range(8):
                    g[j * C + i] = geo[rows[i], j]
                _initial(meas, rows[i], start, qt, rt, g, x, p, i)
                _record(x, rows[i], record_at, next_g, 0, out, f, i, n_record)
        t += 1
        n_active = 0
        for i in range(C):
            active[i] = alive[i] and t - off[i] < length[i]
            n_active += active[i]
            ok[i] = True
        if n_active == 0:
            break  # every filter loaded has ended, and none is left to load
        steps += n_active
        # each lane's sample as one offset into the flat series: a 3-D index per value is
        # slower (its negative-index checks and a short-circuit are branches in the lane loop)
        for i in range(C):
            if active[i]:
                first = (rows[i] * n_samples + t - off[i]) * M
                fine = True
                for k in range(M):
                    v = samples[first + k]
                    fine = fine & (v - v == 0.0)  # finite
                    z[k * C + i] = v
                ok[i] = fine
            else:
                for k in range(M):
                    z[k * C + i] = 0.0
        x_old[:] = x
        p, p_old = p_old, p  # the prior stays in p_old; _process_moments writes all of p

        # predict
        _centre_trig(x, g, centre, gap, True)
        _shares(z, gap, wb, we)
        upper_factor(p_old, chol, SCALE, DIRECTION_VARIANCE_FLOOR, ok)
        _process(x, chol, prop, g, dt, wb, we, centre, trig, pt)
        for i in range(C):  # model.process_noise: a held β does not spread
            qs[5 * C + i] = qt[5 * C + i] * wb[i]
        _process_moments(prop, x, p_old, chol, qs, xm, p)
        # update
        upper_factor(p, chol, SCALE, DIRECTION_VARIANCE_FLOOR, ok)
        _observe(xm, chol, zs, g, centre, trig, pt, gap)
        _moments(zs, rt, zm, szz)  # the wheel speeds' block: szz's first rows
        cross_covariance(chol, zs, pxz)
        linear_rows(xm, p, rt, zm, szz, pxz)
        cholesky(szz, schol, dinv, ok)
        whiten(pxz, schol, dinv, gain)
        correct(xm, gain, schol, dinv, z, zm, x, p, y)
        _nis(y, nis)
        _checks(x, x_old, p, z, dt, ok, finite, oob)

        for i in range(C):
            if not active[i]:
                for s in range(N):
                    x[s * C + i] = x_old[s * C + i]
                for ab in range(NP):
                    p[ab * C + i] = p_old[ab * C + i]
                continue
            f, ti = lane[i], t - off[i]
            if finite[i]:
                stats[1, f] += nis[i]
                stats[2, f] += 1
                if has_truth:
                    tv, tw, tb = truth[rows[i], ti, 0], truth[rows[i], ti, 1], truth[rows[i], ti, 2]
                    if abs(tv) >= model.HOLD_SPEED:  # β is defined only while moving
                        nees = _nees(x, p, i, tv, tw, tb)
                        if nees - nees == 0.0:  # finite (P's block may have lost rank)
                            stats[3, f] += nees
                            stats[4, f] += 1
                strikes[i] = strikes[i] + 1 if oob[i] else 0
                lost = strikes[i] >= model.LOST_STEPS
                if lost:  # lost from the first step out of bounds (run_filters blanks poses)
                    stats[0, f] = ti - model.LOST_STEPS + 1
                else:
                    _record(x, rows[i], record_at, next_g, ti, out, f, i, n_record)
            else:
                diverged_at[f] = ti
                lost = True
            if lost:  # park the lane on a harmless state until it takes the next filter
                alive[i] = False
                for s in range(N):
                    x[s * C + i] = 0.0
                for ab in range(NP):
                    p[ab * C + i] = 0.0
                for a in range(N):
                    p[(a * (a + 1) // 2 + a) * C + i] = 1e-2
    return steps


@numba.njit(**JIT)
def _record(x, row, record_at, next_g, t, out, f, i, n_record):
    """Write lane i's state (its first out.shape[2] components) as filter f's at every grid
    point due at its time t."""
    k = next_g[i]
    while k < n_record and record_at[row, k] == t:
        for s in range(out.shape[2]):
            out[f, k, s] = x[s * C + i]
        k += 1
    next_g[i] = k


def thread_shares(filter_lengths: np.ndarray, threads: int) -> list[np.ndarray]:
    """The filters (indices into filter_lengths (F,), each filter's series length) each of
    ``threads`` threads runs, in the order its lanes take them: longest first, dealt in blocks
    of C round robin, so every thread gets long and short ones. Longest first (the LPT rule of
    scheduling) leaves the short filters for the end, where they fill the lanes that lost
    filters freed, so a thread's lanes end at about the same step; short first, the last long
    ones run on with the other lanes idle (``python scripts/bench schedule`` measures both on
    a tuning call; BENCHMARKS.md, "Longest first"). A filter's numbers do not depend on its
    lane or when it starts, so the order changes no bit."""
    return deal_blocks(np.argsort(-filter_lengths, kind="stable"), threads)


def deal_blocks(order: np.ndarray, threads: int) -> list[np.ndarray]:
    """The filters of ``order`` (F,) dealt to ``threads`` threads in blocks of C, round robin,
    each thread's in the given order."""
    block = np.arange(order.size) // C
    return [order[block % threads == k] for k in range(threads)]


def _filter_all(
    meas, rows, lengths, q, r, start, record_at, g, dt, out, div, truth, stats, order=None
):
    """Run every filter through ``_filter_chunk`` on numba's thread count, in
    ``thread_shares`` (or ``order`` dealt by ``deal_blocks``), and return the filter-steps;
    each thread keeps its C lanes busy (``_filter_chunk`` releases the GIL). Threads from Python
    rather than ``prange``: a parallel kernel links its callees in as weak symbols, which a
    process that compiled them resolves to its own separately optimized copies and one that
    loads the cache to the cached ones — the two differed in the last bits. Without a
    parallel kernel a cold run equals a warm one (tests/estimator/test_ukf.py checks it, with
    the helpers from numba's cache and compiled afresh)."""
    # a read-only input would be another signature, i.e. another full compile
    meas, rows, lengths, q, r, start, record_at, g, truth = (
        a if a.flags.writeable else a.copy()
        for a in (meas, rows, lengths, q, r, start, record_at, g, truth)
    )
    n_blocks = (rows.size + C - 1) // C
    threads = max(1, min(numba.get_num_threads(), n_blocks))

    def share(filters: np.ndarray) -> int:
        return _filter_chunk(
            meas, rows, lengths, q, r, start, record_at, g, dt, filters, out, div, truth, stats
        )

    if order is None:
        shares = thread_shares(lengths[rows], threads)
    else:
        shares = deal_blocks(order, threads)
    _load_or_compile(
        (meas, rows, lengths, q, r, start, record_at, g, dt, shares[0], out, div, truth, stats)
    )
    if threads == 1:
        return share(shares[0])
    with ThreadPoolExecutor(threads) as pool:
        return sum(pool.map(share, shares))


def _load_or_compile(arguments: tuple) -> None:
    """``_filter_chunk`` for these arguments' types, loaded from numba's cache; where the cache
    lacks it, a child process compiles it into the cache first, so that every process runs the
    cached code. A process that compiles the kernel itself runs other code than one that loads
    it: the callees LLVM leaves as calls resolve there to their separately optimized copies,
    and the last bits differed. The child runs under an exclusive lock on a file in
    ``kernel_folder()``: processes of one machine that share the cache (a node's Dask workers)
    compile it once, and the others wait and load it (numba's cache has no lock: side by side
    each would compile). Where the cache cannot hold it (no writable kernel folder, or the
    child failed), this process compiles it."""
    global _compiled
    if _filter_chunk.signatures:
        return  # this process has it
    types = tuple(numba.typeof(a) for a in arguments)
    if not _cached(types):
        try:
            folder = kernel_folder()
            folder.mkdir(parents=True, exist_ok=True)
            lock = open(folder / "ukf.compile.lock", "a")  # held across the compile
        except OSError:
            lock = None
        if lock is not None:
            with lock:
                fcntl.flock(lock, fcntl.LOCK_EX)
                if not _cached(types):
                    _compiled = True
                    subprocess.run([sys.executable, "-c", _COMPILE_IN_CHILD], capture_output=True)
    _filter_chunk.compile(types)  # from the cache, or here where the cache has none


# the child of ``_load_or_compile``: the tiny call of ``compile_kernel``, compiled in-process
_COMPILE_IN_CHILD = (
    "from odobench.estimator import ukf\nukf._in_child = True\nukf.compile_kernel()\n"
)
_in_child = False  # this process is that child: it compiles the kernel itself
_compiled = False  # this process had the kernel compiled (by its child, or itself)


def _cached(types: tuple) -> bool:
    """Whether numba's cache holds ``_filter_chunk`` for these argument types and this CPU
    (its index, read as numba reads it; False in the child, which must compile, or where
    numba's cache internals are not what this expects)."""
    if _in_child:
        return True  # the child compiles in-process: no second child
    try:
        cache = _filter_chunk._cache
        key = cache._index_key(types, _filter_chunk.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # another numba: the child finds out, at a second's cost
        return False


@dataclass(frozen=True)
class FilterResult:
    """poses: (N, G, 3) x, y (m), θ (rad) at the requested samples — (N, G, 10) whole states
    with ``full_state`` — NaN where a filter had diverged or was lost, or the sample lies beyond
    its series; diverged_at, lost_at: (N,) step of divergence / of losing the track (the first
    step of ``model.LOST_STEPS`` out of ``model.out_of_bounds``), −1 for none; filter_steps:
    steps computed in all; nis_sum, nis_count: (N,) the NIS summed over the steps filtered and
    their number (mean NIS = sum / count, χ² expectation 9, the measurement dimension);
    nees_sum, nees_count: (N,) the same for the NEES of (v, ω, β) against ``truth`` over the
    steps where the true |v| ≥ ``model.HOLD_SPEED`` (expectation 3; 0 counts without truth)."""

    poses: np.ndarray
    diverged_at: np.ndarray
    filter_steps: int
    lost_at: np.ndarray | None = None
    nis_sum: np.ndarray | None = None
    nis_count: np.ndarray | None = None
    nees_sum: np.ndarray | None = None
    nees_count: np.ndarray | None = None

    @property
    def diverged(self) -> np.ndarray:
        return self.diverged_at >= 0

    @property
    def lost(self) -> np.ndarray:
        """(N,) lost its track while staying finite."""
        return self.lost_at >= 0

    @property
    def failed_at(self) -> np.ndarray:
        """(N,) the step from which a filter has no poses (diverged or lost), −1 for none."""
        return np.maximum(self.diverged_at, self.lost_at)

    @property
    def nis_mean(self) -> np.ndarray:
        """(N,) mean NIS per step (NaN without steps); χ² expectation 9."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.nis_sum / self.nis_count

    @property
    def nees_mean(self) -> np.ndarray:
        """(N,) mean NEES of (v, ω, β) (NaN without truth); χ² expectation 3."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.nees_sum / self.nees_count


def _array(name, value, shape, dtype=np.float64):
    a = np.ascontiguousarray(value, dtype=dtype)
    if a.shape != shape:
        raise OdobenchError(f"ukf: {name} must have shape {shape}, got {a.shape}")
    return a


def compile_kernel() -> None:
    """Compile the kernel (or load it from numba's cache) with one tiny call: about 30 s and
    0.3 GB once per machine and source folder, then a second (stale cached kernels are
    dropped first: ``drop_stale_kernels``). Run it once before starting
    processes that share this machine's cache (a sweep's local workers), so that they load
    the kernel instead of compiling it side by side."""
    zeros = np.zeros((1, 2, M))
    zeros[..., :4] = 1.0  # a moving vehicle: a well-posed first step
    run_filters(
        zeros,
        rows=np.zeros(1, np.int64),
        q_diag=np.ones((1, N)),
        r_diag=np.ones((1, M)),
        start_poses=np.zeros((1, 3)),
        r_xy=np.ones((4, 2)),
        dt=conventions.SAMPLE_TIME,
    )


def compiled_here() -> bool:
    """Whether this process had the kernel compiled (by the child of ``_load_or_compile``, or
    itself) rather than finding it in numba's cache (False before its first run)."""
    return _compiled or sum(_filter_chunk.stats.cache_misses.values()) > 0


def compiled_signatures() -> list[str]:
    """The argument types the kernel is compiled for (or loaded from numba's cache) in this
    process: one, whatever the inputs (``run_filters`` converts them to it); each other one
    would cost another full compile."""
    return [str(s) for s in _filter_chunk.signatures]


def run_filters(
    measurements: np.ndarray,
    *,
    rows: np.ndarray,
    q_diag: np.ndarray,
    r_diag: np.ndarray,
    start_poses: np.ndarray,
    r_xy: np.ndarray,
    dt: float,
    lengths: np.ndarray | None = None,
    record_at: np.ndarray | None = None,
    full_state: bool = False,
    truth: np.ndarray | None = None,
    order: np.ndarray | None = None,
) -> FilterResult:
    """Run N filters over shared measurement series.

    measurements: (S, T, 9) series (wheel speeds m/s, yaw rate rad/s, steering rad);
    rows: (N,) which series each filter reads; q_diag (N, 10), r_diag (N, 9) variances;
    start_poses: (S, 3) the true start pose of each series; r_xy: (4, 2) m, or (S, 4, 2) the
    wheel positions the filters of each series assume (a fleet of calibrations); dt: s;
    lengths: (S,) valid samples of each series (default T; shorter series are padded);
    record_at: (S, G) ascending sample indices to write the pose at, −1 for none
    (default: every sample, G = T); full_state: record all 10 state components, not the pose;
    truth: (S, T, 3) the true v (m/s), ω (rad/s), β (rad) of each series, for the NEES;
    order: (N,) a permutation of the filters, the order in which the lanes take them, dealt
    to numba's threads in blocks of C (``deal_blocks``); default longest series first
    (``thread_shares``). The order changes no result, only how busy the lanes are.

    The first call in a process drops stale cached kernels (``drop_stale_kernels``) before
    the kernel is loaded or compiled.
    """
    _drop_stale_kernels_once()
    meas = np.ascontiguousarray(measurements, dtype=np.float64)
    if meas.ndim != 3 or meas.shape[2] != model.N_MEAS or meas.shape[1] < 1:
        raise OdobenchError(f"ukf: measurements must have shape (S, T, 9), got {meas.shape}")
    n_series, n_samples, _ = meas.shape
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    if rows.ndim != 1 or rows.size == 0:
        raise OdobenchError(f"ukf: rows must be a non-empty 1-D array, got shape {rows.shape}")
    if rows.min() < 0 or rows.max() >= n_series:
        raise OdobenchError(
            f"ukf: rows must index the {n_series} series, got {rows.min()}..{rows.max()}"
        )
    n = rows.size
    q = _array("q_diag", q_diag, (n, model.N_STATE))
    r = _array("r_diag", r_diag, (n, model.N_MEAS))
    for name, a in (("q_diag", q), ("r_diag", r)):
        if not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise OdobenchError(f"ukf: {name} must hold finite variances > 0")
    start = _array("start_poses", start_poses, (n_series, 3))
    r_xy = np.asarray(r_xy, dtype=np.float64)
    r_xy = _array("r_xy", r_xy, (4, 2) if r_xy.ndim == 2 else (n_series, 4, 2))
    if not np.all(np.isfinite(r_xy)):
        raise OdobenchError("ukf: r_xy must hold finite wheel positions")
    if not (math.isfinite(dt) and dt > 0):
        raise OdobenchError(f"ukf: dt must be a finite number > 0, got {dt}")
    if lengths is None:
        lengths = np.full(n_series, n_samples)
    lengths = _array("lengths", lengths, (n_series,), np.int64)
    if lengths.min() < 1 or lengths.max() > n_samples:
        raise OdobenchError(f"ukf: lengths must lie in 1..{n_samples}")
    if record_at is None:
        record_at = np.broadcast_to(np.arange(n_samples), (n_series, n_samples))
    record_at = np.ascontiguousarray(record_at, dtype=np.int64)
    if record_at.ndim != 2 or record_at.shape[0] != n_series:
        raise OdobenchError(
            f"ukf: record_at must have shape ({n_series}, G), got {record_at.shape}"
        )
    valid = record_at >= 0
    if np.any(record_at >= n_samples) or np.any(np.diff(np.where(valid, record_at, n_samples)) < 0):
        raise OdobenchError("ukf: record_at must hold ascending sample indices (−1 at the end)")

    truth = np.zeros((0, 0, 3)) if truth is None else _array("truth", truth, (*meas.shape[:2], 3))
    if order is not None:
        order = np.ascontiguousarray(order, dtype=np.int64)
        if order.shape != (n,) or not np.array_equal(np.sort(order), np.arange(n)):
            raise OdobenchError(f"ukf: order must be a permutation of the {n} filters")

    poses = np.full((n, record_at.shape[1], model.N_STATE if full_state else 3), np.nan)
    diverged_at = np.full(n, -1, np.int64)
    stats = np.zeros((5, n))
    stats[0] = -1
    per_series = np.broadcast_to(r_xy, (n_series, 4, 2))
    geometry = np.ascontiguousarray(
        np.concatenate([per_series[..., 0], per_series[..., 1]], axis=1)
    )
    steps = _filter_all(
        meas,
        rows,
        lengths,
        q,
        r,
        start,
        record_at,
        geometry,
        float(dt),
        poses,
        diverged_at,
        truth,
        stats,
        order,
    )
    lost_at = stats[0].astype(np.int64)
    lost = lost_at >= 0  # a lost filter has no poses from its first step out of bounds on
    poses[lost] = np.where(
        (record_at[rows[lost]] >= lost_at[lost, None])[..., None], np.nan, poses[lost]
    )
    return FilterResult(
        poses=poses,
        diverged_at=diverged_at,
        filter_steps=int(steps),
        lost_at=lost_at,
        nis_sum=stats[1],
        nis_count=stats[2].astype(np.int64),
        nees_sum=stats[3],
        nees_count=stats[4].astype(np.int64),
    )
