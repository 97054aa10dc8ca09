"""The written-out linear algebra (``estimator.lane_algebra``) against the loops it replaces:
the same numbers to the last bit, on random well-posed and ill-posed lanes."""

import math

import numba
import numpy as np
import pytest

from odobench.estimator import lane_algebra as la
from odobench.estimator.fastmath import FLAGS
from odobench.estimator.sigma_points import DIRECTION_VARIANCE_FLOOR, weights

C, N, M, ML = la.C, la.N, la.M, la.ML
NP, MP = N * (N + 1) // 2, M * (M + 1) // 2
SCALE = weights(N)[2]
WC = weights(N)[1]
JIT = dict(error_model="numpy", fastmath=FLAGS, cache=True)  # the loops compile once


@numba.njit(**JIT)
def loop_upper_factor(a, out, scale, floor_from, floor, ok, tmp, inv):
    for jr in range(N):
        j = N - 1 - jr
        jj = (j * (j + 1) // 2 + j) * C
        for i in range(C):
            v = a[jj + i] * scale
            fs = floor * scale
            tmp[i] = (fs if fs > v else v) if j >= floor_from else v
        for k in range(j + 1, N):
            kj = (k * (k + 1) // 2 + j) * C
            for i in range(C):
                tmp[i] -= out[kj + i] * out[kj + i]
        for i in range(C):
            good = tmp[i] > 0.0 and tmp[i] < np.inf
            ok[i] = ok[i] and good
            piv = math.sqrt(tmp[i]) if good else 1.0
            out[jj + i] = piv
            inv[i] = 1.0 / piv
        for r in range(j):
            jr_ = (j * (j + 1) // 2 + r) * C
            for i in range(C):
                tmp[i] = a[jr_ + i] * scale
            for k in range(j + 1, N):
                kr = (k * (k + 1) // 2 + r) * C
                kj = (k * (k + 1) // 2 + j) * C
                for i in range(C):
                    tmp[i] -= out[kr + i] * out[kj + i]
            for i in range(C):
                out[jr_ + i] = tmp[i] * inv[i]


@numba.njit(**JIT)
def loop_cholesky(a, out, dinv, ok, tmp):
    for j in range(M):
        jj = (j * (j + 1) // 2 + j) * C
        for i in range(C):
            tmp[i] = a[jj + i]
        for k in range(j):
            jk = (j * (j + 1) // 2 + k) * C
            for i in range(C):
                tmp[i] -= out[jk + i] * out[jk + i]
        for i in range(C):
            good = tmp[i] > 0.0 and tmp[i] < np.inf
            ok[i] = ok[i] and good
            piv = math.sqrt(tmp[i]) if good else 1.0
            out[jj + i] = piv
            dinv[j * C + i] = 1.0 / piv
        for r in range(j + 1, M):
            rj = (r * (r + 1) // 2 + j) * C
            for i in range(C):
                tmp[i] = a[rj + i]
            for k in range(j):
                rk = (r * (r + 1) // 2 + k) * C
                jk = (j * (j + 1) // 2 + k) * C
                for i in range(C):
                    tmp[i] -= out[rk + i] * out[jk + i]
            for i in range(C):
                out[rj + i] = tmp[i] * dinv[j * C + i]


@numba.njit(**JIT)
def loop_whiten(pxz, schol, dinv, u, tmp):
    for a in range(N):
        for m in range(M):
            for i in range(C):
                tmp[i] = pxz[(a * M + m) * C + i]
            for k in range(m):
                mk = (m * (m + 1) // 2 + k) * C
                for i in range(C):
                    tmp[i] -= schol[mk + i] * u[(a * M + k) * C + i]
            for i in range(C):
                u[(a * M + m) * C + i] = tmp[i] * dinv[m * C + i]


@numba.njit(**JIT)
def loop_correct(xm, u, schol, dinv, z, zm, x, p, y, tmp):
    for m in range(M):
        for i in range(C):
            tmp[i] = z[m * C + i] - zm[m * C + i]
        for k in range(m):
            mk = (m * (m + 1) // 2 + k) * C
            for i in range(C):
                tmp[i] -= schol[mk + i] * y[k * C + i]
        for i in range(C):
            y[m * C + i] = tmp[i] * dinv[m * C + i]
    for a in range(N):
        for i in range(C):
            acc = xm[a * C + i]
            for m in range(M):
                acc += u[(a * M + m) * C + i] * y[m * C + i]
            x[a * C + i] = acc
    for a in range(N):
        for b in range(a + 1):
            ab = (a * (a + 1) // 2 + b) * C
            for i in range(C):
                acc = p[ab + i]
                for m in range(M):
                    acc -= u[(a * M + m) * C + i] * u[(b * M + m) * C + i]
                p[ab + i] = acc


@numba.njit(**JIT)
def loop_cross_covariance(chol, dz, pxz, wc1):
    for k in range(3, N):
        for m in range(ML):
            zp, zn = ((1 + k) * ML + m) * C, ((1 + N + k) * ML + m) * C
            for i in range(C):
                dz[zp + i] -= dz[zn + i]
    for a in range(N):
        for m in range(ML):
            am = (a * M + m) * C
            for i in range(C):
                acc = 0.0
                for k in range(3, N):
                    u = chol[(k * (k + 1) // 2 + a) * C + i] if k >= a else 0.0
                    acc += u * dz[((1 + k) * ML + m) * C + i]
                pxz[am + i] = wc1 * acc


@numba.njit(**JIT)
def loop_linear_rows(xm, p, noise, zm, szz, pxz, floor_from, floor):
    for m in range(ML, M):
        s = 4 if m == ML else m + 1
        for i in range(C):
            zm[m * C + i] = xm[s * C + i]
        for a in range(N):
            hi, lo = max(a, s), min(a, s)
            ab = (hi * (hi + 1) // 2 + lo) * C
            am = (a * M + m) * C
            for i in range(C):
                v = p[ab + i]
                pxz[am + i] = (floor if floor > v else v) if (a == s and s >= floor_from) else v
        mb = m * (m + 1) // 2 * C
        for b in range(m + 1):
            for i in range(C):
                szz[mb + b * C + i] = pxz[(s * M + b) * C + i]
        for i in range(C):
            szz[mb + m * C + i] += noise[m * C + i]


def _packed_spd(rng, n, bad):
    """C random SPD matrices (packed lower, n(n+1)/2 rows of C lanes); ``bad`` lanes get a
    negative, a NaN or an infinite diagonal entry, and tiny direction variances elsewhere."""
    a = rng.normal(size=(C, n, n)) * rng.uniform(1e-3, 1, (C, 1, 1))
    cov = a @ a.transpose(0, 2, 1) + 1e-6 * np.eye(n)
    cov[: C // 4, 5:, :] *= 1e-5
    cov[: C // 4, :, 5:] *= 1e-5
    tril = np.tril_indices(n)
    packed = np.ascontiguousarray(cov[:, tril[0], tril[1]].T)
    if bad:
        diag = [r * (r + 1) // 2 + r for r in range(n)]
        packed[diag[n - 2], -1] = -1.0
        packed[diag[1], -2] = np.nan
        packed[diag[3], -3] = np.inf
        packed[diag[0], -4] = -0.0
    return packed.ravel()


def _same(a, b):
    assert a.dtype == b.dtype and a.shape == b.shape
    assert np.array_equal(a.view(np.uint8), b.view(np.uint8)), np.flatnonzero(a != b)[:10]


@pytest.mark.parametrize("bad", [False, True])
def test_upper_factor_equals_its_loops_to_the_bit(bad):
    rng = np.random.default_rng(1 + bad)
    a = _packed_spd(rng, N, bad)
    out1, out2 = np.full(NP * C, 7.0), np.full(NP * C, 7.0)
    ok1, ok2 = np.ones(C, np.bool_), np.ones(C, np.bool_)
    ok1[5] = ok2[5] = False
    loop_upper_factor(
        a, out1, SCALE, la.FLOOR_FROM, DIRECTION_VARIANCE_FLOOR, ok1, np.empty(C), np.empty(C)
    )
    la.upper_factor(a, out2, SCALE, DIRECTION_VARIANCE_FLOOR, ok2)
    _same(out1, out2)
    _same(ok1, ok2)
    assert ok2.sum() == C - 1 - 4 * bad


@pytest.mark.parametrize("bad", [False, True])
def test_cholesky_equals_its_loops_to_the_bit(bad):
    rng = np.random.default_rng(3 + bad)
    a = _packed_spd(rng, M, bad)
    out1, out2 = np.full(MP * C, 7.0), np.full(MP * C, 7.0)
    d1, d2 = np.empty(M * C), np.empty(M * C)
    ok1, ok2 = np.ones(C, np.bool_), np.ones(C, np.bool_)
    loop_cholesky(a, out1, d1, ok1, np.empty(C))
    la.cholesky(a, out2, d2, ok2)
    _same(out1, out2)
    _same(d1, d2)
    _same(ok1, ok2)


def test_whiten_correct_equal_their_loops_to_the_bit():
    rng = np.random.default_rng(5)
    s = _packed_spd(rng, M, False)
    schol, dinv, ok = np.empty(MP * C), np.empty(M * C), np.ones(C, np.bool_)
    la.cholesky(s, schol, dinv, ok)
    pxz = rng.normal(size=N * M * C)
    u1, u2 = np.empty(N * M * C), np.empty(N * M * C)
    loop_whiten(pxz, schol, dinv, u1, np.empty(C))
    la.whiten(pxz, schol, dinv, u2)
    _same(u1, u2)
    xm, z, zm = rng.normal(size=N * C), rng.normal(size=M * C), rng.normal(size=M * C)
    p = _packed_spd(rng, N, False)
    x1, x2, p1, p2 = np.empty(N * C), np.empty(N * C), p.copy(), p.copy()
    y1, y2 = np.empty(M * C), np.empty(M * C)
    loop_correct(xm, u1, schol, dinv, z, zm, x1, p1, y1, np.empty(C))
    la.correct(xm, u2, schol, dinv, z, zm, x2, p2, y2)
    _same(y1, y2)
    _same(x1, x2)
    _same(p1, p2)


def test_cross_covariance_and_linear_rows_equal_their_loops_to_the_bit():
    rng = np.random.default_rng(6)
    chol = rng.normal(size=NP * C)
    dz = rng.normal(size=(2 * N + 1) * ML * C)
    dz[: ML * C] = np.nan  # the centre's row is not read
    pxz1, pxz2 = np.full(N * M * C, 7.0), np.full(N * M * C, 7.0)
    loop_cross_covariance(chol, dz.copy(), pxz1, WC[1])
    la.cross_covariance(chol, dz, pxz2)
    _same(pxz1, pxz2)
    xm, noise = rng.normal(size=N * C), rng.uniform(1e-4, 1e-2, M * C)
    p = _packed_spd(rng, N, False)
    zm1, zm2 = np.full(M * C, 7.0), np.full(M * C, 7.0)
    szz1, szz2 = np.full(MP * C, 7.0), np.full(MP * C, 7.0)
    loop_linear_rows(xm, p, noise, zm1, szz1, pxz1, la.FLOOR_FROM, DIRECTION_VARIANCE_FLOOR)
    la.linear_rows(xm, p, noise, zm2, szz2, pxz2)
    _same(pxz1, pxz2)
    _same(zm1, zm2)
    _same(szz1, szz2)
