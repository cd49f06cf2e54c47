"""Fused closed-form IK kernel (eqs. 19-39, corrected), compiled with Numba when present.

:func:`ik_kernel` is one loop over targets for one base branch (both elbows),
written without branches or library calls (the elementary functions come from
:mod:`redkin._vmath`) so that LLVM vectorises it. :func:`ik_both_bases` runs
it for both bases over chunks of the batch, compiled once serial (small
batches) and once with parallel chunks (large batches). Without Numba (or with the
environment variable ``REDKIN_NO_NUMBA=1``), :mod:`redkin.inverse` uses its
pure NumPy twin instead; the tests check that both agree.
"""
from __future__ import annotations

import math
import types

import numpy as np

from . import _vmath as V

# Status bits (see redkin.inverse.Status)
BASE_AXIS, SHOULDER, TOO_FAR, TOO_NEAR = 1, 2, 4, 8
Q_LIMIT = (16, 32, 64, 128)

#: |cos q3| may exceed 1 by this much (rounding) and still count as reachable.
REACH_TOL = 1e-13
#: A joint may exceed a limit by this much (rad, rounding); it is then clipped onto the limit.
LIMIT_TOL = 1e-13
#: S (|AC|, m) at or below this fraction of l2 + l3 counts as the wrist at the shoulder.
SHOULDER_TOL = 1e-13

TAU = 2.0 * math.pi


def fit_limit(v, lo, hi):
    """v (in (-pi, pi]) or the equivalent v + 2k pi inside [lo, hi] (clipped); NaN if none."""
    inside = (v >= lo - LIMIT_TOL) and (v <= hi + LIMIT_TOL)
    d = v - lo
    alt = lo + (d - TAU * math.floor(d * V.INV_TAU))        # the equivalent in [lo, lo + 2 pi)
    alt = alt - TAU if (alt > hi + LIMIT_TOL) and (alt - TAU >= lo - LIMIT_TOL) else alt
    w = v if inside else alt
    w = min(max(w, lo), hi)
    return w if (inside or alt <= hi + LIMIT_TOL) else math.nan


def _elbow_pair(xp, yp, k1, k2, l2, l3, s_tol, h2):
    """For one base branch: (far, near, shoulder, q2 and q3 for elbow +1, q2 and q3 for elbow -1).

    The triangle A B C has sides l2, l3 and S = |AC|. Reach is judged on
    cos q3 = (S^2 - l2^2 - l3^2) / (2 l2 l3) (eqs. 29-31, corrected). The angles
    come from atan2 of the triangle's doubled area K = l2 l3 sin|q3| (Heron's
    formula in factored form) against the law-of-cosines terms, which stays
    accurate where arccos does not: near full stretch and with the wrist near
    the shoulder.
    """
    S2 = xp * xp + yp * yp
    S = math.sqrt(S2)
    c3 = (S2 - k1) / k2
    far = c3 > 1.0 + REACH_TOL
    near = c3 < -1.0 - REACH_TOL
    shoulder = S <= s_tol
    heron = ((l2 + l3) - S) * ((l2 + l3) + S) * (S - (l2 - l3)) * (S + (l2 - l3))
    K = 0.5 * math.sqrt(max(heron, 0.0))
    a3 = V.atan2(K, 0.5 * (S2 - k1))                     # |q3|, eqs. (29)-(31)
    phi = V.atan2(yp, xp)                                # eq. (19), atan2
    alpha = V.atan2(K, 0.5 * (S2 + l2 * l2 - l3 * l3))   # angle at A, eq. (27)
    q3p = math.pi if shoulder else a3
    q3m = math.pi if shoulder else V.wrap(-a3)
    q2p = V.wrap(h2 if shoulder else phi - alpha)        # eq. (28)
    q2m = V.wrap(h2 if shoulder else phi + alpha)
    return far, near, shoulder, q2p, q3p, q2m, q3m


def _fit_branch(q1, q2, q3, q4, lim, flag0, far, near, shoulder):
    """Fit one branch into the limits ``lim`` (lo1, hi1, ..., hi4): (v1, v2, v3, v4, status), NaN if invalid."""
    v1 = fit_limit(q1, lim[0], lim[1])
    v2 = fit_limit(q2, lim[2], lim[3])
    v3 = fit_limit(q3, lim[4], lim[5])
    v4 = fit_limit(q4, lim[6], lim[7])
    reach = (TOO_FAR if far else 0) | (TOO_NEAR if near else 0)
    flag = flag0 | reach
    flag |= SHOULDER if (shoulder and reach == 0) else 0
    flag |= 0 if (reach or v1 == v1) else Q_LIMIT[0]
    flag |= 0 if (reach or v2 == v2) else Q_LIMIT[1]
    flag |= 0 if (reach or v3 == v3) else Q_LIMIT[2]
    flag |= 0 if (reach or v4 == v4) else Q_LIMIT[3]
    nan = math.nan
    if flag >= TOO_FAR:
        return nan, nan, nan, nan, flag
    return v1, v2, v3, v4, flag


def ik_kernel(X, Y, Z, E, H1, H2, geo, base, P1, P2, P3, P4, PS, M1, M2, M3, M4, MS):
    """Both elbow branches of one base branch (``base`` = +1 or -1) for every target.

    X, Y, Z (N,) target coordinates (m); E, H1, H2 (N,) eps and the q1 / q2
    hints (rad); geo = (l1, l2, l3, l4, lo1, hi1, ..., lo4, hi4). Writes the
    joints of elbow +1 to P1..P4 and its status bits to PS, elbow -1 to
    M1..M4 and MS; NaN where invalid. Every array is 1-D and contiguous: with
    unit-stride loads and stores and no library calls, LLVM vectorises the loop.
    """
    n = X.shape[0]
    l1, l2, l3, l4 = geo[0], geo[1], geo[2], geo[3]
    s_tol = SHOULDER_TOL * (l2 + l3)
    k1 = l2 * l2 + l3 * l3
    k2 = 2.0 * l2 * l3
    lim = (geo[4], geo[5], geo[6], geo[7], geo[8], geo[9], geo[10], geo[11])   # hoisted: no loads in the loop
    for i in range(n):
        x = X[i]
        y = Y[i]
        big = max(abs(x), abs(y))                       # r = hypot(x, y), safe from underflow
        axis = big == 0.0
        t = min(abs(x), abs(y)) / (1.0 if axis else big)
        r = big * math.sqrt(1.0 + t * t)
        q1 = V.wrap(H1[i] if axis else V.atan2(y, x))   # eq. (35), atan2; -pi becomes pi
        q1 = V.wrap(q1 + math.pi) if base < 0.0 else q1
        ce, se = V.cos_sin(E[i])
        ew = V.wrap(E[i])
        xp = base * r - l4 * ce                          # eqs. (36), (38); x'' = +-r by the base branch
        yp = (Z[i] - l1) - l4 * se                       # eqs. (37), (39)
        flag0 = BASE_AXIS if axis else 0
        far, near, sh, q2p, q3p, q2m, q3m = _elbow_pair(xp, yp, k1, k2, l2, l3, s_tol, H2[i])
        P1[i], P2[i], P3[i], P4[i], PS[i] = _fit_branch(q1, q2p, q3p, V.wrap(ew - q2p - q3p), lim, flag0, far, near, sh)
        M1[i], M2[i], M3[i], M4[i], MS[i] = _fit_branch(q1, q2m, q3m, V.wrap(ew - q2m - q3m), lim, flag0, far, near, sh)


def ik_both_bases(P, E, H1, H2, geo, O, ST, nchunks):
    """The four branches into O (4, 4, N) [branch, joint, target] and ST (4, N), ``nchunks`` chunks in parallel.

    P (N, 3) targets; E, H1, H2 (N,) eps and the hints, any strides (a
    broadcast scalar has stride 0). Each chunk copies its columns into
    contiguous rows, then runs :func:`ik_kernel` for base +1 and base -1.
    """
    n = P.shape[0]
    for c in prange(nchunks):
        a = c * n // nchunks
        b = (c + 1) * n // nchunks
        X = np.ascontiguousarray(P[a:b, 0])
        Y = np.ascontiguousarray(P[a:b, 1])
        Z = np.ascontiguousarray(P[a:b, 2])
        e = np.ascontiguousarray(E[a:b])
        h1 = np.ascontiguousarray(H1[a:b])
        h2 = np.ascontiguousarray(H2[a:b])
        for k in range(2):
            ik_kernel(X, Y, Z, e, h1, h2, geo, 1.0 - 2.0 * k,
                      O[2 * k, 0, a:b], O[2 * k, 1, a:b], O[2 * k, 2, a:b], O[2 * k, 3, a:b], ST[2 * k, a:b],
                      O[2 * k + 1, 0, a:b], O[2 * k + 1, 1, a:b], O[2 * k + 1, 2, a:b], O[2 * k + 1, 3, a:b],
                      ST[2 * k + 1, a:b])


prange = range
ik_serial = ik_parallel = None   # (set when Numba is present)
if V.NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True)
    fit_limit, _elbow_pair, _fit_branch = (V.NUMBA.njit(inline="always", **_jit)(f) for f in (fit_limit, _elbow_pair, _fit_branch))
    ik_kernel = V.NUMBA.njit(**_jit)(ik_kernel)
    ik_serial = V.NUMBA.njit(**_jit)(ik_both_bases)
    prange = V.NUMBA.prange
    # a renamed copy, so that Numba's cache keeps the parallel build apart from the serial one
    _par = types.FunctionType(ik_both_bases.__code__, ik_both_bases.__globals__, "ik_both_bases_parallel")
    _par.__qualname__ = "ik_both_bases_parallel"
    ik_parallel = V.NUMBA.njit(parallel=True, **_jit)(_par)
