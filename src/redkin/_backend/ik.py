"""Fused closed-form IK kernel (eqs. 19-39, corrected), compiled with Numba when present.

:func:`ik_kernel` is one loop over targets for one base branch (both elbows),
written without branches or library calls (the elementary functions come from
:mod:`redkin._backend.vmath`) so that LLVM vectorises it. :func:`ik_both_bases` runs
it for both bases over the batch in cache-sized blocks (:func:`chunk_blocks`); a large batch
runs as parts side by side in threads (:func:`redkin._backend.in_threads`: the same serial ``nogil``
kernel, no second ``parallel=True`` build to compile). Without Numba (or with the
environment variable ``REDKIN_NO_NUMBA=1``), :func:`ik_numpy`, its pure NumPy
twin, runs instead; the tests check that both agree.
"""
from __future__ import annotations

import math

__all__ = ["solve", "buffers", "ik_one", "ik_numpy", "fit_limits_numpy", "elbow_angles", "BASE_AXIS", "SHOULDER", "TOO_FAR", "TOO_NEAR", "Q_LIMIT",
           "INSIDE_OFFSET", "OFFSET_TOL", "lateral", "radial", "base_points",
           "REACH_TOL", "LIMIT_TOL", "SHOULDER_TOL"]

import numpy as np

from . import NUMBA, in_threads, kernel, renamed
from . import vmath as V

# Status bits (see redkin.kinematics.Status)
BASE_AXIS, SHOULDER, TOO_FAR, TOO_NEAR = 1, 2, 4, 8
Q_LIMIT = (16, 32, 64, 128)

#: |cos q3| may exceed 1 by this much (rounding) and still count as reachable.
REACH_TOL = 1e-13
#: A joint may exceed a limit by this much (rad, rounding); it is then clipped onto the limit.
LIMIT_TOL = 1e-13
#: S (|AC|, m) at or below this fraction of l2 + l3 counts as the wrist at the shoulder.
SHOULDER_TOL = 1e-13

TAU = 2.0 * math.pi
#: A target this much (relative) inside the offset cylinder hypot(x, y) = |d| still counts as on it (rounding).
OFFSET_TOL = 1e-13
#: The status of a target inside the offset cylinder (hypot(x, y) < |d|): both reach bits, a pair no other
#: target can have (the wrist cannot be both too far and too near), so it is told apart without a new bit.
INSIDE_OFFSET = TOO_FAR | TOO_NEAR


def lateral(geo, k):
    """The lateral offset d (m) of a packed geometry whose link and limit entries end at index k: geo[k], or 0."""
    return geo[k] if geo.shape[0] > k else 0.0


def radial(geo, k):
    """The radial offset a (m) of a packed geometry whose link and limit entries end at index k: geo[k + 1], or 0.

    The offsets follow the links and limits as ``(d, a)`` when a != 0, ``(d,)`` when only d != 0
    (:class:`redkin.models.ArmModel`).
    """
    return geo[k + 1] if geo.shape[0] > k + 1 else 0.0


def fit_limit(v, lo, hi):
    """v (in (-pi, pi]) or the equivalent v + 2k pi inside [lo, hi] (clipped); NaN if none."""
    inside = (v >= lo - LIMIT_TOL) and (v <= hi + LIMIT_TOL)
    d = v - lo
    alt = lo + (d - TAU * np.floor(d * V.INV_TAU))          # the equivalent in [lo, lo + 2 pi) (a float floor:
                                                            # no round trip through an integer)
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
    the shoulder. ``q2 = phi -+ alpha`` (eq. 28; phi the direction of AC, eq. 19,
    alpha the angle at A, eq. 27) is taken in one atan2 as the angle of the
    product ``(xp + i yp)(c -+ i K)``, ``c = (S^2 + l2^2 - l3^2) / 2``: already in
    (-pi, pi], no wrap.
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
    c = 0.5 * (S2 + l2 * l2 - l3 * l3)                   # |AC| l2 cos(alpha); K = |AC| l2 sin(alpha)
    q3p = math.pi if shoulder else a3
    q3m = math.pi if (shoulder or a3 >= math.pi) else -a3
    q2p = h2 if shoulder else V.atan2(yp * c - xp * K, xp * c + yp * K)     # eq. (28), phi - alpha
    q2m = h2 if shoulder else V.atan2(yp * c + xp * K, xp * c - yp * K)     # phi + alpha
    return far, near, shoulder, q2p, q3p, q2m, q3m


def _fit_branch(v1, q2, q3, q4, lim, flag0, far, near, shoulder):
    """Fit q2..q4 of one branch into ``lim`` (lo1, hi1, ..., hi4), v1 the fitted q1: (v1..v4, status), NaN if invalid."""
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


def shared_terms(x, y, z, e, h1, l1, l4, lo1, hi1, d):
    """The terms of one target that both base branches share: (rho, q1 fitted for base +1, for base -1, eps,
    l4 cos, y').

    ``rho`` is the planar reach |m| of the end point in the chain plane: with
    ``r = hypot(x, y)``, ``rho = r`` for d = 0 (0 exactly on the base axis,
    which flags BASE_AXIS) and ``rho = sqrt(r^2 - d^2)`` for a lateral offset d
    (NaN inside the offset cylinder r < |d|). The base angles: d = 0,
    ``q1 = atan2(y, x)`` and q1 + pi (eq. 35); d != 0, with the chain plane at
    ``Rz(q1) (m, d)``: ``q1 = atan2(y, x) - atan2(d, rho)`` (= asin(d / r)) for base
    +1 (m = +rho) and ``atan2(y, x) + atan2(d, rho) + pi`` for base -1 (m = -rho:
    turning the plane through pi puts the offset on the other side).
    ``e`` and ``h1`` within +-2^20 rad (the callers reduce larger values exactly).
    """
    big = max(abs(x), abs(y))                       # r = hypot(x, y), safe from underflow
    axis = big == 0.0
    t = min(abs(x), abs(y)) / (1.0 if axis else big)
    r = big * math.sqrt(1.0 + t * t)
    if d == 0.0:                                    # the paper's arm: the arithmetic of eq. (35) alone
        q1 = V.wrap(h1 if axis else V.atan2(y, x))      # eq. (35), atan2; -pi becomes pi
        v1p = fit_limit(q1, lo1, hi1)
        v1m = fit_limit(V.wrap(q1 + math.pi), lo1, hi1)  # base -1: the arm reaching back over its axis
    else:
        ad = abs(d)
        inside = r < ad * (1.0 - OFFSET_TOL)
        r = math.nan if inside else math.sqrt(max((r - ad) * (r + ad), 0.0))
        th = V.atan2(y, x)
        a = V.atan2(d, r)                               # asin(d / r), the offset's angle seen from the axis
        v1p = fit_limit(V.wrap(th - a), lo1, hi1)
        v1m = fit_limit(V.wrap(V.wrap(th + a) + math.pi), lo1, hi1)
    ew, lce, yp = eps_terms(z, e, l1, l4)
    return r, v1p, v1m, ew, lce, yp


def eps_terms(z, e, l1, l4):
    """The terms of :func:`shared_terms` that depend on eps: (eps wrapped, l4 cos eps, y' = z - l1 - l4 sin eps)."""
    ew = V.wrap(e)
    ce, se = V.cos_sin_wrapped(ew)
    return ew, l4 * ce, (z - l1) - l4 * se   # eqs. (37), (39): y'


def base_pair(r, v1, ew, lce, yp, h2, base, l2, l3, s_tol, k1, k2, lim, d, a):
    """Both elbows of one base branch (``base`` +1 or -1) from the shared terms: 10 values (q, status; q, status).

    ``r`` the planar reach rho of :func:`shared_terms` (NaN inside the offset
    cylinder: both reach bits, :data:`INSIDE_OFFSET`); ``d`` the lateral offset
    (the base axis is a free-q1 point only for d = 0); ``a`` the radial offset:
    the end point lies at ``m = base rho - a`` from the shoulder in the chain plane.
    """
    flag0 = BASE_AXIS if (r == 0.0 and d == 0.0) else 0
    inside = r != r
    xp = (base * r - lce) if a == 0.0 else ((base * r - a) - lce)
    far, near, sh, q2p, q3p, q2m, q3m = _elbow_pair(xp, yp, k1, k2, l2, l3, s_tol, h2)   # eqs. (36), (38)
    far = far | inside
    near = near | inside
    a1, a2, a3, a4, sa = _fit_branch(v1, q2p, q3p, V.wrap(ew - q2p - q3p), lim, flag0, far, near, sh)  # eq. (34)
    b1, b2, b3, b4, sb = _fit_branch(v1, q2m, q3m, V.wrap(ew - q2m - q3m), lim, flag0, far, near, sh)
    return a1, a2, a3, a4, sa, b1, b2, b3, b4, sb


def kernel_consts(geo):
    """(l1, l2, l3, l4, shoulder tolerance, l2^2 + l3^2, 2 l2 l3, the 8 limits) of the packed geometry."""
    l2, l3 = geo[1], geo[2]
    return (geo[0], l2, l3, geo[3], SHOULDER_TOL * (l2 + l3), l2 * l2 + l3 * l3, 2.0 * l2 * l3,
            (geo[4], geo[5], geo[6], geo[7], geo[8], geo[9], geo[10], geo[11]))


def shared_kernel(X, Y, Z, E, H1, geo, R, V1P, V1M, EW, LCE, YP):
    """:func:`shared_terms` of every target into the rows R .. YP (N,), one vectorised loop (one per case of d)."""
    l1, l4, lo1, hi1 = geo[0], geo[3], geo[4], geo[5]
    d = lateral(geo, 12)
    if d == 0.0:
        for i in range(X.shape[0]):
            R[i], V1P[i], V1M[i], EW[i], LCE[i], YP[i] = shared_terms_inlined(X[i], Y[i], Z[i], E[i], H1[i], l1, l4,
                                                                              lo1, hi1, 0.0)
    else:
        for i in range(X.shape[0]):
            R[i], V1P[i], V1M[i], EW[i], LCE[i], YP[i] = shared_terms_inlined(X[i], Y[i], Z[i], E[i], H1[i], l1, l4,
                                                                              lo1, hi1, d)


def ik_kernel(R, V1, EW, LCE, YP, H2, geo, base, P1, P2, P3, P4, PS, M1, M2, M3, M4, MS):
    """Both elbow branches of one base branch (``base`` = +1 or -1) for every target.

    R, V1, EW, LCE, YP (N,): the shared terms of :func:`shared_kernel` (V1 the
    fitted q1 of this base); H2 (N,) the q2 hints (rad); geo = (l1, l2, l3, l4,
    lo1, hi1, ..., lo4, hi4[, d]). Writes the joints of elbow +1 to P1..P4 and its
    status bits to PS, elbow -1 to M1..M4 and MS; NaN where invalid. Every array
    is 1-D and contiguous: with unit-stride loads and stores and no library
    calls, LLVM vectorises the loop.
    """
    _, l2, l3, _, s_tol, k1, k2, lim = kernel_consts(geo)
    d = lateral(geo, 12)
    a = radial(geo, 12)
    for i in range(R.shape[0]):
        P1[i], P2[i], P3[i], P4[i], PS[i], M1[i], M2[i], M3[i], M4[i], MS[i] = base_pair_inlined(
            R[i], V1[i], EW[i], LCE[i], YP[i], H2[i], base, l2, l3, s_tol, k1, k2, lim, d, a)


def ik_one(x, y, z, e, h1, h2, geo, sel, O, ST, OK):
    """One target (floats; eps and the hints within +-2^20 rad): the branches into small arrays.

    ``sel`` = -1: all four branches in :data:`BRANCHES` order, O (4, 4) [branch, joint],
    ST and OK (4,); ``sel`` = 0..3: that branch only, into O (1, 4), ST and OK (1,).
    ST gets the status bits, OK ``status < TOO_FAR`` (valid). The same
    operations as the batch kernel, so the same numbers.
    """
    l1, l2, l3, l4, s_tol, k1, k2, lim = kernel_consts(geo)
    d = lateral(geo, 12)
    ar = radial(geo, 12)
    r, v1p, v1m, ew, lce, yp = shared_terms_inlined(x, y, z, e, h1, l1, l4, lim[0], lim[1], d)
    o = O.reshape(O.size)
    st = ST.reshape(ST.size)
    ok = OK.reshape(OK.size)
    for b in range(2):
        if sel >= 0 and sel // 2 != b:
            continue
        a1, a2, a3, a4, sa, b1, b2, b3, b4, sb = base_pair_inlined(r, v1p if b == 0 else v1m, ew, lce, yp, h2,
                                                            1.0 - 2.0 * b, l2, l3, s_tol, k1, k2, lim, d, ar)
        for el in range(2):
            k = 2 * b + el
            if sel >= 0 and sel != k:
                continue
            j = 0 if sel >= 0 else k
            s = sa if el == 0 else sb
            o[4 * j] = a1 if el == 0 else b1
            o[4 * j + 1] = a2 if el == 0 else b2
            o[4 * j + 2] = a3 if el == 0 else b3
            o[4 * j + 3] = a4 if el == 0 else b4
            st[j] = s
            ok[j] = s < TOO_FAR


def ik_both_bases(P, E, H1, H2, geo, O, ST, nchunks):
    """The four branches into O (4, 4, N) [branch, joint, target] and ST (4, N), in ``nchunks`` chunks.

    P (N, 3) targets; E (N,) eps, H1, H2 the hints, each (N,) or (1,) (one value for every
    target: a broadcast eps or hint is not copied); all C-contiguous (:func:`solve` makes them so:
    one compiled signature). Each chunk runs in blocks of :data:`BLOCK` targets: it copies
    the block's columns into contiguous rows, computes the shared terms once
    (:func:`shared_kernel`), then runs :func:`ik_kernel` for base +1 and base -1. The rows
    (12 of BLOCK floats, allocated once per chunk) stay in the L1/L2 cache, so that only the
    inputs and the outputs pass through memory.
    """
    n = P.shape[0]
    for c in range(nchunks):
        chunk_blocks(P, E, H1, H2, geo, O, ST, c * n // nchunks, (c + 1) * n // nchunks)


def chunk_blocks(P, E, H1, H2, geo, O, ST, a, b):
    """Targets a <= i < b of :func:`ik_both_bases`, in blocks of :data:`BLOCK` (a kernel: :func:`solve` runs the
    parts of a large batch in threads with it)."""
    W = np.empty((12, BLOCK))
    for s in range(a, b, BLOCK):
        e = min(s + BLOCK, b)
        m = e - s
        block_rows(P, E, H1, H2, s, e, W)
        shared_kernel(W[0, :m], W[1, :m], W[2, :m], W[3, :m], W[4, :m], geo,
                      W[6, :m], W[7, :m], W[8, :m], W[9, :m], W[10, :m], W[11, :m])
        both_bases(W[6, :m], W[7, :m], W[8, :m], W[9, :m], W[10, :m], W[11, :m], W[5, :m], geo, O, s, e, 3, ST, s)


def block_rows(P, E, H1, H2, s, e, W):
    """Targets s <= i < e into the rows of W (12, BLOCK): x, y, z, eps, the q1 hint, the q2 hint in rows 0-5.

    An eps or a hint of shape (1,) is that value for every target.
    """
    k0 = 0 if E.shape[0] == 1 else 1
    k1 = 0 if H1.shape[0] == 1 else 1     # element loops, not slice assignments: those compile Numba's
    k2 = 0 if H2.shape[0] == 1 else 1     # shape-mismatch error message (seconds of compile time)
    for j in range(e - s):
        W[0, j] = P[s + j, 0]
        W[1, j] = P[s + j, 1]
        W[2, j] = P[s + j, 2]
        W[3, j] = E[k0 * (s + j)]
        W[4, j] = H1[k1 * (s + j)]
        W[5, j] = H2[k2 * (s + j)]


def shared_rows(m):
    """Six rows (m,) for the shared terms of :func:`shared_kernel`: R, V1P, V1M, EW, LCE, YP."""
    return np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)


def both_bases(R, V1P, V1M, EW, LCE, YP, h2, geo, O, a, b, j3, ST, s0):
    """:func:`ik_kernel` for base +1 and -1 of targets a <= i < b: joints q1, q2, q3 into O[branch, 0..2, a:b],
    q4 into O[branch, j3, a:b], the status into ST[branch, s0 : s0 + b - a] (branches in ``BRANCHES`` order)."""
    s1 = s0 + b - a
    ik_kernel(R, V1P, EW, LCE, YP, h2, geo, 1.0,
              O[0, 0, a:b], O[0, 1, a:b], O[0, 2, a:b], O[0, j3, a:b], ST[0, s0:s1],
              O[1, 0, a:b], O[1, 1, a:b], O[1, 2, a:b], O[1, j3, a:b], ST[1, s0:s1])
    ik_kernel(R, V1M, EW, LCE, YP, h2, geo, -1.0,
              O[2, 0, a:b], O[2, 1, a:b], O[2, 2, a:b], O[2, j3, a:b], ST[2, s0:s1],
              O[3, 0, a:b], O[3, 1, a:b], O[3, 2, a:b], O[3, j3, a:b], ST[3, s0:s1])


def base_points_kernel(P, Ti, out):
    """Targets P (N, 3) in the link frame to the base frame O into ``out`` (N, 3): ``R^T (p - t)``.

    ``Ti`` the 12 floats of :func:`redkin.kinematics.inverse.to_base` (R^T row-major, then t); the
    operations, in their order, of its one-target path, so the same floats.
    """
    a0, a1, a2, b0, b1, b2, c0, c1, c2, t0, t1, t2 = (Ti[0], Ti[1], Ti[2], Ti[3], Ti[4], Ti[5], Ti[6], Ti[7],
                                                      Ti[8], Ti[9], Ti[10], Ti[11])
    for i in range(P.shape[0]):
        u, v, w = P[i, 0] - t0, P[i, 1] - t1, P[i, 2] - t2
        out[i, 0] = (u * a0 + v * a1) + w * a2
        out[i, 1] = (u * b0 + v * b1) + w * b2
        out[i, 2] = (u * c0 + v * c1) + w * c2


shared_terms_inlined, base_pair_inlined = shared_terms, base_pair   # (compiled apart below, with Numba)
#: Targets per block of :func:`ik_both_bases`: its 12 rows of floats (24 KB) fit the L1 data cache.
BLOCK = 256
ik_serial = None   # (set when Numba is present)
_base_points = None
if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True, forceinline=False)
    _inline = dict(_jit, forceinline=True)   # LLVM inlines it; Numba types it once
    kernel_consts, lateral, radial = (NUMBA.njit(**_jit)(f) for f in (kernel_consts, lateral, radial))
    fit_limit, eps_terms, _elbow_pair, _fit_branch = (
        NUMBA.njit(inline="always", **_jit)(f) for f in (fit_limit, eps_terms, _elbow_pair, _fit_branch))
    # Numba types an inline="always" callee again at every call site: most of the compile time was that.
    # The vectorised loops (shared_kernel, ik_kernel) and ik_one (the single call) take these two inlined by LLVM
    # (forceinline: typed once, LLVM's alwaysinline; the same SIMD loop and the same floats, bit for bit),
    # for SIMD and for the microseconds of one call; the other scalar kernels (n links, eps sets, nearest)
    # call them as functions compiled once (timed no slower, within noise: redundancy_map, nearest, n links).
    # vmath's functions, kernel_consts, lateral and radial are plain functions LLVM inlines (the same SIMD loop).
    shared_terms_inlined = NUMBA.njit(**_inline)(renamed(shared_terms, "shared_terms_inlined"))
    base_pair_inlined = NUMBA.njit(**_inline)(renamed(base_pair, "base_pair_inlined"))
    shared_terms = NUMBA.njit(**_jit)(shared_terms)
    base_pair = NUMBA.njit(**_jit)(base_pair)
    shared_kernel = NUMBA.njit(**_jit)(shared_kernel)
    ik_kernel = NUMBA.njit(**_jit)(ik_kernel)
    shared_rows = NUMBA.njit(**_inline)(shared_rows)
    both_bases = NUMBA.njit(**_inline)(both_bases)
    block_rows = NUMBA.njit(**_jit)(block_rows)
    chunk_blocks = kernel("d2 d1 d1 d1 d1 d3w B2w q q", **_jit)(chunk_blocks)   # (in_threads runs it on parts)
    ik_one = kernel("d d d d d d d1 q d2w B1w ?1w", **_jit)(ik_one)
    ik_serial = kernel("d2 d1 d1 d1 d1 d3w B2w q", **_jit)(ik_both_bases)
    _base_points = kernel("d2 d1 d2w", **_jit)(base_points_kernel)


def base_points(P, Ti):
    """:func:`base_points_kernel` compiled, on P (N, 3) (made C-contiguous float64): a new (N, 3) array; None without
    Numba."""
    if _base_points is None:
        return None
    P = np.ascontiguousarray(P, dtype=np.float64)
    out = np.empty(P.shape)
    _base_points(P, np.ascontiguousarray(Ti, dtype=np.float64), out)
    return out


# ---------------------------------------------------------------------------------------------
# the NumPy twin and the dispatcher
# ---------------------------------------------------------------------------------------------
SMALL = 4096  # batches up to this size run the serial kernel (no thread start-up)
CHUNKS = 64   # chunks of a large n-link batch (its nlink_chunks), shared out to the threads


def _wrap(a):
    """:func:`redkin._backend.vmath.wrap` on arrays (|a| <= 2^20), the same operations."""
    k = np.ceil((a - np.pi) * V.INV_TAU)
    w = ((a - k * V.TC1) - k * V.TC2) - k * V.TC3
    return np.minimum(np.where(w <= -np.pi, w + TAU, w), np.pi)


def offset_terms_numpy(X, Y, d):
    """:func:`shared_terms` for d != 0 on arrays: (rho, q1 of base +1, q1 of base -1 before the last wrap, inside)."""
    r = np.hypot(X, Y)
    ad = abs(d)
    inside = r < ad * (1.0 - OFFSET_TOL)
    rho = np.where(inside, np.nan, np.sqrt(np.maximum((r - ad) * (r + ad), 0.0)))
    th = np.arctan2(Y, X)
    a = np.arctan2(d, rho)
    return rho, _wrap(th - a), _wrap(th + a) + np.pi, inside


def _triangle(l2, l3, xp, yp):
    """S2, c3, |q3|, the doubled area K and c = (S2 + l2^2 - l3^2) / 2, as :func:`_elbow_pair` takes them."""
    S2 = xp * xp + yp * yp
    S = np.sqrt(S2)
    k1 = l2 * l2 + l3 * l3
    c3 = (S2 - k1) / (2.0 * l2 * l3)
    heron = ((l2 + l3) - S) * ((l2 + l3) + S) * (S - (l2 - l3)) * (S + (l2 - l3))
    K = 0.5 * np.sqrt(np.maximum(heron, 0.0))
    return S2, c3, np.arctan2(K, 0.5 * (S2 - k1)), K, 0.5 * (S2 + l2 * l2 - l3 * l3)


def elbow_angles(l2, l3, xp, yp):
    """The planar two-link solution of eqs. (19)-(31): arrays (S2, c3, |q3|, alpha, phi).

    For the wrist C = (xp, yp) relative to the shoulder A: ``S2 = |AC|^2``,
    ``c3 = cos q3`` (reach is ``|c3| <= 1``), ``|q3|`` and the angle ``alpha``
    at A by atan2 against the triangle's doubled area (Heron), and ``phi`` the
    direction of AC; then ``q3 = elbow |q3|``, ``q2 = phi - elbow alpha``. Out of
    reach the area is taken as 0 (the angles of the nearest reachable triangle).
    """
    S2 = xp * xp + yp * yp
    S = np.sqrt(S2)
    c3 = (S2 - l2 * l2 - l3 * l3) / (2 * l2 * l3)
    heron = ((l2 + l3) - S) * ((l2 + l3) + S) * (S - (l2 - l3)) * (S + (l2 - l3))
    area2 = 0.5 * np.sqrt(np.maximum(heron, 0.0))        # l2 l3 sin|q3|, see _elbow_pair
    a3 = np.arctan2(area2, 0.5 * (S2 - l2 * l2 - l3 * l3))
    alpha = np.arctan2(area2, 0.5 * (S2 + l2 * l2 - l3 * l3))
    return S2, c3, a3, alpha, np.arctan2(yp, xp)


def ik_numpy(geo, X, Y, Z, E, H1, H2, bases, elbows):
    """Pure NumPy twin of :func:`ik_kernel`: (N, B*E, 4) joints and (N, B*E) status, branches bases x elbows.

    The same formulas on whole arrays; terms shared by the branches are
    computed once per target or per base branch. ``geo`` is the packed
    (l1, l2, l3, l4, lo1, hi1, ..., lo4, hi4[, d]); ``bases``, ``elbows`` are
    sequences of +-1.0. E and the hints within +-2^20 rad, as for the kernel.
    Targets far out of reach (|p| near the float64 limit) overflow to inf in
    the invalid branches only, silently, as in the kernel.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return _ik_numpy(geo, X, Y, Z, E, H1, H2, bases, elbows)


def _ik_numpy(geo, X, Y, Z, E, H1, H2, bases, elbows):
    """:func:`ik_numpy` without the error-state guard."""
    l1, l2, l3, l4 = (float(v) for v in geo[:4])
    limits = np.asarray(geo[4:12], dtype=float).reshape(4, 2)
    r = np.hypot(X, Y)
    d = float(lateral(np.asarray(geo), 12))
    ar = float(radial(np.asarray(geo), 12))
    axis = r == 0.0
    if d == 0.0:
        q1 = _wrap(np.where(axis, H1, np.arctan2(Y, X)))
        cyl = None
    else:                                                    # the chain plane at d: see shared_terms
        r, q1, q1m, cyl = offset_terms_numpy(X, Y, d)
        axis = np.zeros_like(axis)
    ew = _wrap(E)
    ce, se = np.cos(ew), np.sin(ew)
    yp = (Z - l1) - l4 * se
    nk = len(bases) * len(elbows)
    Q = np.empty((nk, 4, X.size))                            # [branch, joint, target]: contiguous rows
    st = np.empty((nk, X.size), dtype=np.int64)
    k = 0
    for sb in bases:
        xp = (sb * r - l4 * ce) if ar == 0.0 else (sb * r - ar) - l4 * ce
        S2, c3, a3, K, c = _triangle(l2, l3, xp, yp)
        reach = np.where(c3 > 1 + REACH_TOL, TOO_FAR, 0) | np.where(c3 < -1 - REACH_TOL, TOO_NEAR, 0)
        shoulder = (np.sqrt(S2) <= SHOULDER_TOL * (l2 + l3)) & (reach == 0)
        if cyl is not None:
            reach = reach | np.where(cyl, INSIDE_OFFSET, 0)
        flag = np.where(axis, BASE_AXIS, 0) | reach | np.where(shoulder, SHOULDER, 0)
        for el in elbows:
            Q[k, 2] = np.where(shoulder, np.pi, el * a3)
            Q[k, 1] = np.where(shoulder, H2, np.arctan2(yp * c - el * xp * K, xp * c + el * yp * K))  # phi - el alpha
            Q[k, 0] = (q1 + (np.pi if sb < 0 else 0.0)) if cyl is None else (q1 if sb > 0 else q1m)
            Q[k, 3] = ew - Q[k, 1] - Q[k, 2]
            st[k] = flag
            k += 1
    Q, st = fit_limits_numpy(_wrap(Q), st, limits, Q_LIMIT)
    return Q.transpose(2, 0, 1), st.astype(np.uint8).T


def fit_limits_numpy(Q, st, limits, bits):
    """The NumPy twins' joint-limit fit (what ``fit_limit`` does in the kernels): Q (K, J, N) wrapped angles (rad)
    of K branches, J joints, N targets; st (K, N) status bits; limits (J, 2) rad; bits (J,) each joint's limit bit.

    An angle outside its limits becomes its equivalent +-2 pi inside them where there is one; otherwise its joint's
    bit is set (not for unreachable targets); angles are clipped into the limits and NaN where unreachable.
    Returns the new (Q, st); the inputs are not modified.
    """
    lo, hi = limits[:, 0, None], limits[:, 1, None]
    tol = LIMIT_TOL
    inside = (Q >= lo - tol) & (Q <= hi + tol)
    if not inside.all():                                     # equivalents +-2 pi inside the limits
        alt = lo + np.mod(Q - lo, 2 * np.pi)
        alt = np.where((alt > hi + tol) & (alt - 2 * np.pi >= lo - tol), alt - 2 * np.pi, alt)
        fits = inside | (alt <= hi + tol)
        Q = np.where(inside, Q, alt)
        unreachable = (st & (TOO_FAR | TOO_NEAR)) != 0
        for j in range(Q.shape[1]):
            st = st | np.where(fits[:, j] | unreachable, 0, bits[j])
    Q = np.clip(Q, lo, hi)
    Q[np.broadcast_to((st >= TOO_FAR)[:, None, :], Q.shape)] = np.nan
    return Q, st


_BRANCH_SIGNS = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))   # redkin.kinematics.BRANCHES


def buffers(n):
    """Fresh output arrays of :func:`solve` for n targets: O (4, 4, n) float64 [branch, joint, target], ST (4, n) uint8."""
    return np.empty((4, 4, n)), np.empty((4, n), dtype=np.uint8)


def _hint(H):
    """An eps or hint row (N,) as the kernel takes it: C-contiguous float64, or (1,) where it is one value broadcast."""
    if H.ndim == 1 and H.shape[0] > 1 and H.strides[0] == 0:
        return np.ascontiguousarray(H[:1], dtype=float)
    return np.ascontiguousarray(H, dtype=float)


def solve(geo, P, E, H1, H2, branch=None, out=None):
    """Joints and status of all four branches, (N, 4, 4) and (N, 4), or of one, (N, 4) and (N,).

    P (N, 3) targets; E, H1, H2 (N,) eps and the free-joint hints, each within
    +-2^20 rad (reduce larger values first); ``geo`` the packed geometry;
    ``branch`` None (all four, in ``BRANCHES`` order) or an index 0-3. ``out``:
    (O, ST) as from :func:`buffers` (all four branches only), written in
    place (other layouts through one copy: the kernels take C-contiguous arrays only); views of them are returned. Runs the compiled kernel (serial for
    small batches, in two threads' halves for large ones) or, without Numba,
    :func:`ik_numpy`.
    """
    if ik_serial is None:
        if branch is None:
            bases = elbows = (1.0, -1.0)
        else:
            bases, elbows = ((_BRANCH_SIGNS[branch][0],), (_BRANCH_SIGNS[branch][1],))
        Q, S = ik_numpy(geo, P[:, 0], P[:, 1], P[:, 2], E, H1, H2, bases, elbows)
        if branch is not None:
            return Q[:, 0], S[:, 0]
        if out is None:
            return Q, S
        O, ST = out
        O.transpose(2, 0, 1)[...] = Q
        ST.T[...] = S
        return O.transpose(2, 0, 1), ST.T
    n = P.shape[0]
    O, ST = buffers(n) if out is None else out
    c = np.ascontiguousarray                                 # the kernels' one layout (no copy if already so)
    P, E, H1, H2 = c(P, dtype=float), _hint(E), _hint(H1), _hint(H2)
    own = O.flags.c_contiguous and ST.flags.c_contiguous     # else: the caller's layout, written once at the end
    O1, ST1 = (O, ST) if own else buffers(n)
    if n <= SMALL:
        ik_serial(P, E, H1, H2, geo, O1, ST1, 1)
    else:                      # halves side by side in threads (the serial nogil kernel: no parallel build)
        in_threads(chunk_blocks, n, P, E, H1, H2, geo, O1, ST1)
    if not own:
        O[...] = O1
        ST[...] = ST1
    if branch is None:
        return O.transpose(2, 0, 1), ST.T
    return O[branch].T, ST[branch]


#: Public names of the twin's array helpers, for the n-link twin (:mod:`redkin._backend.nlink`).
wrap_numpy = _wrap
triangle_numpy = _triangle
