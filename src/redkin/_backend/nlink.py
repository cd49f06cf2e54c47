"""The general n-link IK kernel (eqs. 40-42 "in segments", then eqs. 19-39), compiled with Numba when present.

For an arm of n planar links the last n - 2 links are peeled off the end
point at their given absolute angles ``phi_3 .. phi_n`` (rad):
``(x', y') = (base r, z - l1) - sum_{k>=3} l_k (cos phi_k, sin phi_k)`` (eq. 41
read backwards, with the base rotation of eq. 42 undone), and the first two
links solve the two-link cosine law exactly as :mod:`redkin._backend.ik` does,
with the same building blocks (:func:`~redkin._backend.ik.shared_terms`,
:func:`~redkin._backend.ik.fit_limit`, and the vectorised two-link loop
:func:`~redkin._backend.ik.ik_kernel` itself on contiguous rows).
The remaining joints are the differences ``q_{k+1} = phi_k - phi_{k-1}``
(eq. 40), each fitted into its limits. For n = 3 this is the paper's
eqs. (36)-(39) with the same operations as the special kernel, so the same
numbers (the tests check it); the special kernel stays the one
:func:`redkin.kinematics.ik_all` runs for n = 3 (it is leaner).

Status bits as in :mod:`redkin._backend.ik`, with joint j's limit bit
``16 << j`` (uint16: up to 12 joints). :func:`nlink_numpy` is the NumPy twin.
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, in_threads, kernel
from . import ik as K
from . import vmath as V

__all__ = ["solve_n", "nlink_numpy", "limit_bit", "n_of"]

_INF = math.inf


def limit_bit(j):
    """The status bit of joint j (0-based) outside its limits: ``16 << j``."""
    return 16 << j


def n_of(geo):
    """n, the number of planar links, of a packed geometry ``(l1, l_1..l_n, lo1, hi1, ...[, d[, a]])``: len = 3 + 3 n
    (+ 1 with a lateral offset d, + 2 with a radial offset a, :class:`redkin.models.ArmModel`)."""
    return (geo.shape[0] - 3) // 3


def peel_rows(P, PHI, H1, geo, R, V1P, V1M, EW, LCE, YP, EXTRA, O, i0, i1):
    """Targets i0 <= i < i1: the shared terms of the wrist (links 3..n peeled) into contiguous rows, the joints
    q5 .. q_{1+n} into O (every branch) and their limit bits into EXTRA."""
    n = (geo.shape[0] - 3) // 3
    b = 1 + n
    l1 = geo[0]
    l3rd = geo[3] if n >= 3 else 0.0
    d = K.lateral(geo, 3 + 3 * n)
    for i in range(i0, i1):
        e0 = PHI[i, 0] if n >= 3 else 0.0
        r, v1p, v1m, ew, lce, yp = K.shared_terms(P[i, 0], P[i, 1], P[i, 2], e0, H1[i], l1, l3rd, geo[b], geo[b + 1],
                                                  d)
        extra = 0
        prev = ew
        for k in range(1, n - 2):
            wk = V.wrap(PHI[i, k])
            ck, sk = V.cos_sin_wrapped(wk)
            lk = geo[3 + k]
            lce = lce + lk * ck
            yp = yp - lk * sk
            j = 3 + k
            v = K.fit_limit(V.wrap(wk - prev), geo[b + 2 * j], geo[b + 2 * j + 1])
            if v != v:
                extra |= 16 << j
            for br in range(4):
                O[br, j, i] = v
            prev = wk
        j = i - i0
        R[j], V1P[j], V1M[j], EW[j], LCE[j], YP[j], EXTRA[j] = r, v1p, v1m, ew, lce, yp, extra


def merge_rows(O, ST8, EXTRA, ST, n, i0, i1):
    """Targets i0 <= i < i1: the status of every branch (the extra joints' bits unless out of reach), NaN if invalid."""
    for i in range(i0, i1):
        for br in range(4):
            s = np.uint16(ST8[br, i - i0])
            if not (s & (K.TOO_FAR | K.TOO_NEAR)):
                s |= np.uint16(EXTRA[i - i0])
            ST[br, i] = s
            if s >= K.TOO_FAR:
                for j in range(n + 1):
                    O[br, j, i] = math.nan


def nlink_chunks(P, PHI, H1, H2, geo, geo3, O, ST, nchunks, i0, i1):
    """The four branches of the targets i0 <= i < i1, in ``nchunks`` chunks (:func:`solve_n` runs parts of a large
    batch side by side in threads: :func:`redkin._backend.in_threads`).

    Each chunk peels the links into contiguous rows (:func:`peel_rows`), runs the
    n = 3 kernel's vectorised two-link loop (:func:`redkin._backend.ik.ik_kernel`,
    on ``geo3``: l1, l2, l3 and the limits of q1..q4) for base +1 and -1, and
    merges the status bits of the joints beyond q4 (:func:`merge_rows`).
    """
    n = (geo.shape[0] - 3) // 3
    for c in range(nchunks):
        a = i0 + c * (i1 - i0) // nchunks
        e = i0 + (c + 1) * (i1 - i0) // nchunks
        m = e - a
        R, V1P, V1M, EW, LCE, YP = K.shared_rows(m)
        EXTRA = np.empty(m, dtype=np.int64)
        ST8 = np.empty((4, m), dtype=np.uint8)
        peel_rows(P, PHI, H1, geo, R, V1P, V1M, EW, LCE, YP, EXTRA, O, a, e)
        # q4 into row 3 (n = 2: a scratch row past the arm's joints, see solve_n; its limits are +-inf)
        K.both_bases(R, V1P, V1M, EW, LCE, YP, np.ascontiguousarray(H2[a:e]), geo3, O, a, e, 3, ST8, 0)
        merge_rows(O, ST8, EXTRA, ST, n, a, e)


_serial = None
if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True, forceinline=False)
    peel_rows = NUMBA.njit(**_jit)(peel_rows)
    merge_rows = NUMBA.njit(**_jit)(merge_rows)
    _serial = kernel("d2 d2 d1 d1 d1 d1 d3w H2w q q q", **_jit)(nlink_chunks)


def nlink_numpy(geo, X, Y, Z, PHI, H1, H2):
    """NumPy twin of the kernel: (N, 4, 1 + n) joints and (N, 4) uint16 status, branches in ``BRANCHES`` order.

    The same formulas as :func:`redkin._backend.ik.ik_numpy` (for n = 3 the same
    operations), plus the peeled links and the joints ``phi_k - phi_{k-1}``.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return _nlink_numpy(geo, X, Y, Z, PHI, H1, H2)


def _nlink_numpy(geo, X, Y, Z, PHI, H1, H2):
    n = n_of(geo)
    l1, l2, l3 = (float(v) for v in geo[:3])
    L = np.asarray(geo[1:1 + n], dtype=float)
    limits = np.asarray(geo[1 + n:3 + 3 * n], dtype=float).reshape(1 + n, 2)
    wrap = K.wrap_numpy
    r = np.hypot(X, Y)
    axis = r == 0.0
    d = float(K.lateral(np.asarray(geo), 3 + 3 * n))
    ar = float(K.radial(np.asarray(geo), 3 + 3 * n))
    if d == 0.0:
        q1 = wrap(np.where(axis, H1, np.arctan2(Y, X)))
        cyl = None
    else:                                                    # the chain plane at d (redkin._backend.ik.shared_terms)
        r, q1, q1m, cyl = K.offset_terms_numpy(X, Y, d)
        axis = np.zeros_like(axis)
    ew = wrap(PHI.T) if n >= 3 else np.zeros((1, X.size))     # (n - 2, N) wrapped link angles
    lce = L[2] * np.cos(ew[0]) if n >= 3 else np.zeros(X.size)
    yp = (Z - l1) - L[2] * np.sin(ew[0]) if n >= 3 else Z - l1
    for k in range(1, n - 2):
        lce = lce + L[2 + k] * np.cos(ew[k])
        yp = yp - L[2 + k] * np.sin(ew[k])
    Q = np.empty((4, 1 + n, X.size))
    st = np.empty((4, X.size), dtype=np.int64)
    k = 0
    for sb in (1.0, -1.0):
        xp = (sb * r - lce) if ar == 0.0 else (sb * r - ar) - lce
        S2, c3, a3, Kt, c = K.triangle_numpy(l2, l3, xp, yp)
        reach = np.where(c3 > 1 + K.REACH_TOL, K.TOO_FAR, 0) | np.where(c3 < -1 - K.REACH_TOL, K.TOO_NEAR, 0)
        shoulder = (np.sqrt(S2) <= K.SHOULDER_TOL * (l2 + l3)) & (reach == 0)
        if cyl is not None:
            reach = reach | np.where(cyl, K.INSIDE_OFFSET, 0)
        flag = np.where(axis, K.BASE_AXIS, 0) | reach | np.where(shoulder, K.SHOULDER, 0)
        for el in (1.0, -1.0):
            Q[k, 2] = np.where(shoulder, np.pi, el * a3)
            Q[k, 1] = np.where(shoulder, H2, np.arctan2(yp * c - el * xp * Kt, xp * c + el * yp * Kt))
            Q[k, 0] = (q1 + (np.pi if sb < 0 else 0.0)) if cyl is None else (q1 if sb > 0 else q1m)
            if n >= 3:
                Q[k, 3] = ew[0] - Q[k, 1] - Q[k, 2]
            for j in range(4, n + 1):
                Q[k, j] = ew[j - 3] - ew[j - 4]
            st[k] = flag
            k += 1
    Q, st = K.fit_limits_numpy(wrap(Q), st, limits, [limit_bit(j) for j in range(n + 1)])
    return Q.transpose(2, 0, 1), st.astype(np.uint16).T


def geo3_of(geo):
    """The packed 3-link geometry the two-link kernel reads: (l1, l2, l3, l_3 or 0, limits of q1..q4 or +-inf[, d[, a]])."""
    n = n_of(geo)
    lim = np.asarray(geo[1 + n:3 + 3 * n], dtype=float)
    l3rd = geo[3] if n >= 3 else 0.0
    lim4 = lim[:8] if n >= 3 else np.concatenate([lim[:6], [-np.inf, np.inf]])
    return np.ascontiguousarray(np.concatenate([[geo[0], geo[1], geo[2], l3rd], lim4, geo[3 + 3 * n:]]))


def solve_n(geo, P, PHI, H1, H2, branch=None, backend=None):
    """Joints and status of the four branches, (N, 4, 1 + n) and (N, 4) uint16, or of one (``branch`` 0-3).

    P (N, 3) targets (m); PHI (N, n - 2) the absolute angles of links 3..n
    (rad, within +-2^20); H1, H2 (N,) the free-joint hints; ``geo`` the packed
    geometry. ``backend``: None (compiled when Numba is present, else NumPy),
    ``"numpy"`` to force the twin.
    """
    if _serial is None or backend == "numpy":
        Q, S = nlink_numpy(geo, P[:, 0], P[:, 1], P[:, 2], PHI, H1, H2)
    else:
        N = P.shape[0]
        n = n_of(geo)
        O = np.empty((4, max(1 + n, 4), N))             # n = 2: row 3 is the two-link loop's scratch q4
        ST = np.empty((4, N), dtype=np.uint16)
        PHI = PHI if PHI.shape[1] else np.zeros((N, 1))
        c = np.ascontiguousarray                             # the kernels' one layout (no copy if already so)
        P, PHI, H1, H2 = c(P, dtype=float), c(PHI, dtype=float), c(H1, dtype=float), c(H2, dtype=float)
        geo, geo3 = c(geo, dtype=float), geo3_of(geo)
        if N <= K.SMALL:
            _serial(P, PHI, H1, H2, geo, geo3, O, ST, 1, 0, N)
        else:                                           # (chunks of the size the parallel build had)
            in_threads(_serial, N, P, PHI, H1, H2, geo, geo3, O, ST, max(1, K.CHUNKS // NUMBA.get_num_threads()))
        Q, S = O[:, :1 + n].transpose(2, 0, 1), ST.T
    if branch is None:
        return Q, S
    return Q[:, branch], S[:, branch]
