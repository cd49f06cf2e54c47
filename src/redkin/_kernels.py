"""Fused closed-form IK kernel (eqs. 19-39, corrected), compiled with Numba when present.

This module holds one scalar-loop implementation, :func:`ik_kernel`. With Numba
installed it is compiled twice (serial for small batches, parallel over targets
for large ones); without Numba, :mod:`redkin.inverse` uses its pure NumPy path
instead. Set the environment variable ``REDKIN_NO_NUMBA=1`` to force NumPy.
"""
from __future__ import annotations

import math
import os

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


def wrap_scalar(a):
    """Wrap an angle to (-pi, pi]."""
    return math.pi - (math.pi - a) % TAU


def fit_limit(v, lo, hi):
    """v (wrapped) or an equivalent v + 2k pi inside [lo, hi]; NaN if none."""
    if v < lo - LIMIT_TOL or v > hi + LIMIT_TOL:
        v = lo + (v - lo) % TAU
        if v > hi + LIMIT_TOL:
            if v - TAU >= lo - LIMIT_TOL:
                v = v - TAU
            else:
                return math.nan
    return min(max(v, lo), hi)


def ik_kernel(P, E, H1, H2, l1, l2, l3, l4, lim, bases, elbows, Q, ST):
    """All requested branches for every target.

    P (N, 3) targets; E, H1, H2 (N,) eps and the q1 / q2 hints; lim (4, 2);
    bases, elbows (B,), (K,) of +-1. Writes Q (N, B*K, 4) and ST (N, B*K).
    """
    n = P.shape[0]
    nb = bases.shape[0]
    ne = elbows.shape[0]
    s_tol = SHOULDER_TOL * (l2 + l3)
    for i in prange(n):
        x = P[i, 0]
        y = P[i, 1]
        z = P[i, 2]
        r = math.hypot(x, y)
        flag0 = 0
        if r == 0.0:
            q1 = H1[i]
            flag0 = BASE_AXIS
        else:
            q1 = math.atan2(y, x)
        ce = math.cos(E[i])
        se = math.sin(E[i])
        ypp = z - l1                                       # eq. (37)
        for ib in range(nb):
            sb = bases[ib]
            xpp = sb * r                                   # eq. (36), signed for the base branch
            q1b = q1 if sb > 0 else q1 + math.pi           # eq. (35), atan2
            xp = xpp - l4 * ce                             # eq. (38)
            yp = ypp - l4 * se                             # eq. (39)
            S2 = xp * xp + yp * yp
            c3 = (S2 - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)   # eqs. (29)-(31), corrected
            for ie in range(ne):
                k = ib * ne + ie
                flag = flag0
                if c3 > 1.0 + REACH_TOL:
                    flag |= TOO_FAR
                elif c3 < -1.0 - REACH_TOL:
                    flag |= TOO_NEAR
                if flag & (TOO_FAR | TOO_NEAR):
                    for j in range(4):
                        Q[i, k, j] = math.nan
                    ST[i, k] = flag
                    continue
                el = elbows[ie]
                if math.sqrt(S2) <= s_tol:
                    q3 = math.pi
                    q2 = H2[i]
                    flag |= SHOULDER
                else:
                    q3 = el * math.acos(min(1.0, max(-1.0, c3)))
                    # eqs. (19), (27)-(28) in atan2 form
                    q2 = math.atan2(yp, xp) - math.atan2(l3 * math.sin(q3), l2 + l3 * math.cos(q3))
                q4 = E[i] - q2 - q3                        # eq. (34)
                qq = (wrap_scalar(q1b), wrap_scalar(q2), wrap_scalar(q3), wrap_scalar(q4))
                for j in range(4):
                    v = fit_limit(qq[j], lim[j, 0], lim[j, 1])
                    if v != v:
                        flag |= Q_LIMIT[j]
                    Q[i, k, j] = v
                if flag >= TOO_FAR:
                    for j in range(4):
                        Q[i, k, j] = math.nan
                ST[i, k] = flag


prange = range
ik_serial = ik_parallel = None
if not os.environ.get("REDKIN_NO_NUMBA"):
    try:
        import numba
    except ImportError:  # pragma: no cover - exercised where numba is absent
        numba = None
    if numba is not None:
        _jit = dict(cache=True, fastmath=False, nogil=True)
        wrap_scalar = numba.njit(**_jit)(wrap_scalar)
        fit_limit = numba.njit(**_jit)(fit_limit)
        ik_serial = numba.njit(**_jit)(ik_kernel)
        prange = numba.prange
        ik_parallel = numba.njit(parallel=True, **_jit)(ik_kernel)
