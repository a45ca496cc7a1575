"""The compiled core: contact kinematics, eq. (28) and its Sec. VI reductions.

This module is the one implementation of the physics of the right-hand side.
Every function is scalar straight-line code compiled with numba
(``@njit(cache=True, no_cfunc_wrapper=True)``, so the compile cost is paid once per machine and
the machine code is reused from ``__pycache__`` afterwards), without the
C-callable wrapper numba makes by default for functions passed as first-class
values (``no_cfunc_wrapper``: none is; it is first-run compile time saved).
The Python classes (:class:`~multifric.system.UnifiedSystem`, the integrator) only pack
parameters into flat arrays and call in.

Numeric descriptors
-------------------
A body is described by one row of ``bp`` (:data:`BP_SIZE` floats)::

    [kind, 0, 0, 0, 0, mass, I (9, row major), r_cm (3), addr, g (NG)]

``kind`` :data:`BODY_COMPILED`: the contact point is computed by the body's
compiled formula (:mod:`multifric.plugin`), a C function whose address is
``addr`` and whose shape parameters are ``g`` (``Body.shape_params()``); the
built-in ellipsoid (eqs 12-15) and sphere come in this way too.  A body class
that has no formula gets :data:`BODY_GIVEN`: its Python ``contact_point`` is
called and ``s, sdot`` are passed in (``sp`` array), and everything after
the contact point is this same compiled code.

A contact's law rows for its current phase are one row of ``lp``
(:data:`LP_SIZE` floats)::

    [code, mu, a, b, eps, v0_2, v0_3, 0, ...]

``ROWS_STICK``: eqs (38)-(47).  ``ROWS_DIRECTED``: ``F_t = -mu tau1 w`` with
``w = (a v + eps v0) / (b |v| + eps)`` (eqs 50-54): the continuous law is
``a = b = 1``, a fixed direction ``v0`` is ``a = b = 0, eps = 1``.
``ROWS_FORMULA``: ``[code, addr, c (NC)]``, a directed row whose ``(mu w2,
mu w3)`` come from the law's compiled ``slip_formula(c, v2, v3)`` at address
``addr`` (:func:`multifric.plugin.compiled_law_formula`).
``ROWS_GIVEN``: the law's Python ``rows`` were evaluated and are stored in
``lp[7:]`` as ``Y (2x6), Z (2x3), R (2)`` row-major.

Kinematics record (``kin`` row, :data:`KIN_SIZE` floats)::

    C (9) | s (3) | sdot (3) | p (3) | J[:, :3] (9) | v_c (3) | bias (3) | height

(``J[:, 3:]`` is the identity.)
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from .plugin import NG
from ._cachestamp import install_shared_cache as _install_shared_cache
from ._cachestamp import refresh as _refresh_numba_cache

# before any compiled function here or in the loops that inline it is loaded
# from numba's cache: cache them in the folder shared by every copy of these
# sources (keyed by their digest, so never stale); only where numba's own
# locations are used instead, drop that cache if any of their sources changed
if _install_shared_cache() is None:
    _refresh_numba_cache()

BP_ADDR = 18
BP_G = 19
BP_SIZE = BP_G + NG
LP_SIZE = 7 + 12 + 6 + 2
KIN_SIZE = 34
BODY_STATES = 12

BODY_GIVEN = -1.0
BODY_COMPILED = 0.0

ROWS_STICK = 0.0
ROWS_DIRECTED = 1.0
ROWS_GIVEN = 2.0
ROWS_FORMULA = 3.0
LP_ADDR = 1
LP_C = 2

FORM_UNIFIED = 0
FORM_REDUCED = 1

# kin offsets
K_C, K_S, K_SDOT, K_P, K_JW, K_VC, K_BIAS, K_H = 0, 9, 12, 15, 18, 27, 30, 33


@intrinsic
def _call_formula(typingctx, bpi, n0, n1, n2, d0, d1, d2, out):
    """Call the C formula at address ``bpi[BP_ADDR]`` with g = &bpi[BP_G], into out[0:6]."""
    sig = types.void(bpi, n0, n1, n2, d0, d1, d2, out)

    def codegen(context, builder, signature, args):
        b, o = args[0], args[7]
        bptr = context.make_array(signature.args[0])(context, builder, b).data
        optr = context.make_array(signature.args[7])(context, builder, o).data
        i64 = ir.IntType(64)
        addr = builder.fptosi(builder.load(builder.gep(bptr, [ir.Constant(i64, BP_ADDR)])), i64)
        gptr = builder.gep(bptr, [ir.Constant(i64, BP_G)])
        dbl = ir.DoubleType()
        fnty = ir.FunctionType(ir.VoidType(), [dbl.as_pointer()] + [dbl] * 6 + [dbl.as_pointer()])
        builder.call(builder.inttoptr(addr, fnty.as_pointer()), [gptr, *args[1:7], optr])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _call_slip(typingctx, lpk, v1, v2):
    """(z2, z3) of the C slip formula at address ``lpk[LP_ADDR]`` with c = &lpk[LP_C]."""
    sig = types.UniTuple(types.float64, 2)(lpk, v1, v2)

    def codegen(context, builder, signature, args):
        lptr = context.make_array(signature.args[0])(context, builder, args[0]).data
        i64 = ir.IntType(64)
        addr = builder.fptosi(builder.load(builder.gep(lptr, [ir.Constant(i64, LP_ADDR)])), i64)
        cptr = builder.gep(lptr, [ir.Constant(i64, LP_C)])
        dbl = ir.DoubleType()
        buf = cgutils.alloca_once(builder, dbl, size=2)
        fnty = ir.FunctionType(ir.VoidType(), [dbl.as_pointer(), dbl, dbl, dbl.as_pointer()])
        builder.call(builder.inttoptr(addr, fnty.as_pointer()), [cptr, args[1], args[2], buf])
        z2 = builder.load(buf)
        z3 = builder.load(builder.gep(buf, [ir.Constant(i64, 1)]))
        return context.make_tuple(builder, signature.return_type, [z2, z3])

    return sig, codegen


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _contact_point(bpi, n0, n1, n2, d0, d1, d2, sp, out):
    """s, sdot (out[0:6]) of the body described by ``bpi`` for normal n, rate d."""
    if bpi[0] == BODY_GIVEN:  # given by the body's Python contact_point
        for j in range(6):
            out[j] = sp[j]
    else:  # the body's compiled formula (multifric.plugin)
        _call_formula(bpi, n0, n1, n2, d0, d1, d2, out)


@njit(cache=True, no_cfunc_wrapper=True)
def contact_point_eval(bpi, n0, n1, n2, d0, d1, d2, out):
    """:func:`_contact_point` of a compiled body, callable from Python (out[0:6])."""
    _call_formula(bpi, n0, n1, n2, d0, d1, d2, out)


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def quat_C(y, o, C):
    """Direction cosines (eq. 7) of the (normalised) quaternion y[o:o+4]."""
    w, x, yy, z = y[o], y[o + 1], y[o + 2], y[o + 3]
    nn = 1.0 / math.sqrt(w * w + x * x + yy * yy + z * z)
    w *= nn
    x *= nn
    yy *= nn
    z *= nn
    C[0] = 1 - 2 * (yy * yy + z * z)
    C[1] = 2 * (x * yy - w * z)
    C[2] = 2 * (x * z + w * yy)
    C[3] = 2 * (x * yy + w * z)
    C[4] = 1 - 2 * (x * x + z * z)
    C[5] = 2 * (yy * z - w * x)
    C[6] = 2 * (x * z - w * yy)
    C[7] = 2 * (yy * z + w * x)
    C[8] = 1 - 2 * (x * x + yy * yy)


@njit(cache=True, no_cfunc_wrapper=True)
def normal_rate(y, o, out):
    """n (body frame, C[0]) and ndot = n x omega into out[0:6] (for Python bodies)."""
    C = np.empty(9)
    quat_C(y, o, C)
    n0, n1, n2 = C[0], C[1], C[2]
    w0, w1, w2 = y[o + 4], y[o + 5], y[o + 6]
    out[0], out[1], out[2] = n0, n1, n2
    out[3] = n1 * w2 - n2 * w1
    out[4] = n2 * w0 - n0 * w2
    out[5] = n0 * w1 - n1 * w0


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def contact_kin(y, o, bpi, beta, sp, kin):
    """Position and velocity stages of the contact of the body at y[o:o+12] (eqs 10-27)."""
    quat_C(y, o, kin)
    contact_kin_C(y, o + 4, bpi, beta, sp, kin)


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def contact_kin_C(y, o, bpi, beta, sp, kin):
    """As :func:`contact_kin` with C already in kin[0:9] and (omega, v) at y[o:o+6]."""
    C = kin
    n0, n1, n2 = C[0], C[1], C[2]
    w0, w1, w2 = y[o], y[o + 1], y[o + 2]
    d0 = n1 * w2 - n2 * w1  # ndot = n x omega (body frame)
    d1 = n2 * w0 - n0 * w2
    d2 = n0 * w1 - n1 * w0
    ss = kin[K_S:K_S + 6]
    _contact_point(bpi, n0, n1, n2, d0, d1, d2, sp, ss)
    px = ss[0] - bpi[15]
    py = ss[1] - bpi[16]
    pz = ss[2] - bpi[17]
    kin[K_P], kin[K_P + 1], kin[K_P + 2] = px, py, pz
    # J[:, :3] = -C skew(p)
    for r in range(3):
        c0, c1, c2 = C[3 * r], C[3 * r + 1], C[3 * r + 2]
        kin[K_JW + 3 * r] = -(c1 * pz - c2 * py)
        kin[K_JW + 3 * r + 1] = -(-c0 * pz + c2 * px)
        kin[K_JW + 3 * r + 2] = -(c0 * py - c1 * px)
    a0, a1, a2 = w1 * pz - w2 * py, w2 * px - w0 * pz, w0 * py - w1 * px
    e0, e1, e2 = a0 + ss[3], a1 + ss[4], a2 + ss[5]
    c0 = w1 * e2 - w2 * e1
    c1 = w2 * e0 - w0 * e2
    c2 = w0 * e1 - w1 * e0
    for r in range(3):
        vc = y[o + 3 + r] + (C[3 * r] * a0 + C[3 * r + 1] * a1 + C[3 * r + 2] * a2)
        kin[K_VC + r] = vc
        kin[K_BIAS + r] = (C[3 * r] * c0 + C[3 * r + 1] * c1 + C[3 * r + 2] * c2) + beta * vc
    kin[K_H] = -(n0 * px + n1 * py + n2 * pz)


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _direction(lpk, kin):
    """(mu w2, mu w3) of a directed row: the Z entries Z21, Z31 of eqs (51)-(54)."""
    v1, v2 = kin[K_VC + 1], kin[K_VC + 2]
    if lpk[0] == ROWS_FORMULA:
        return _call_slip(lpk, v1, v2)
    speed = math.sqrt(v1 * v1 + v2 * v2)
    mu, a, b, eps = lpk[1], lpk[2], lpk[3], lpk[4]
    d = 1.0 / (b * speed + eps)
    return mu * ((a * v1 + eps * lpk[5]) * d), mu * ((a * v2 + eps * lpk[6]) * d)


@njit(cache=True, no_cfunc_wrapper=True)
def _gauss(A, b, n):
    """Solve A x = b in place (x in b) by Gaussian elimination, partial pivoting.

    Returns False if A is singular."""
    for c in range(n):
        p = c
        best = abs(A[c, c])
        for r in range(c + 1, n):
            v = abs(A[r, c])
            if v > best:
                best, p = v, r
        if best == 0.0:
            return False
        if p != c:
            for j in range(c, n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            b[c], b[p] = b[p], b[c]
        inv = 1.0 / A[c, c]
        for r in range(c + 1, n):
            f = A[r, c] * inv
            if f != 0.0:
                for j in range(c + 1, n):
                    A[r, j] -= f * A[c, j]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for j in range(c + 1, n):
            s -= A[c, j] * b[j]
        b[c] = s / A[c, c]
    return True


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def body_Q(y, o, bpi, g, Q):
    """Q of eq. (32): (-omega x I omega, -M g, 0, 0)."""
    w0, w1, w2 = y[o + 4], y[o + 5], y[o + 6]
    h0 = bpi[6] * w0 + bpi[7] * w1 + bpi[8] * w2
    h1 = bpi[9] * w0 + bpi[10] * w1 + bpi[11] * w2
    h2 = bpi[12] * w0 + bpi[13] * w1 + bpi[14] * w2
    Q[0] = w2 * h1 - w1 * h2
    Q[1] = w0 * h2 - w2 * h0
    Q[2] = w1 * h0 - w0 * h1
    Q[3] = -bpi[5] * g
    Q[4] = 0.0
    Q[5] = 0.0


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _mass_block(A, bpi):
    """W of eq. (30) into A[:6, :6]: the inertia matrix, then M on the diagonal."""
    for r in range(3):
        for c in range(3):
            A[r, c] = bpi[6 + 3 * r + c]
        A[3 + r, 3 + r] = bpi[5]


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def assemble_body(y, o, bpi, lpk, kin, g, A, b):
    """The 9 x 9 block of eq. (28) of one body and its contact (into A, b)."""
    for r in range(9):
        for c in range(9):
            A[r, c] = 0.0
    _mass_block(A, bpi)
    body_Q(y, o, bpi, g, b)
    # X = -J^T (eq. 31)
    for j in range(3):
        for c in range(3):
            A[c, 6 + j] = -kin[K_JW + 3 * j + c]
        A[3 + j, 6 + j] = -1.0
    # normal row, eqs (33)-(37)
    for c in range(3):
        A[6, c] = kin[K_JW + c]
    A[6, 3] = 1.0
    b[6] = -kin[K_BIAS]
    code = lpk[0]
    if code == 0.0:  # sticking, eqs (38)-(47)
        for r in range(1, 3):
            for c in range(3):
                A[6 + r, c] = kin[K_JW + 3 * r + c]
            A[6 + r, 3 + r] = 1.0
            b[6 + r] = -kin[K_BIAS + r]
    elif code == 1.0 or code == ROWS_FORMULA:  # directed friction, eqs (50)-(54)
        z2, z3 = _direction(lpk, kin)
        A[7, 6], A[7, 7] = z2, 1.0
        A[8, 6], A[8, 8] = z3, 1.0
        b[7] = 0.0
        b[8] = 0.0
    else:  # rows given by the law's Python code
        for r in range(2):
            for c in range(6):
                A[7 + r, c] = lpk[7 + 6 * r + c]
            for c in range(3):
                A[7 + r, 6 + c] = lpk[19 + 3 * r + c]
            b[7 + r] = lpk[25 + r]


@njit(cache=True, no_cfunc_wrapper=True)
def solve_body(y, o, bpi, lpk, kin, g, form, x, A):
    """udot (x[0:6]) and tau (x[6:9]) of one body.  Returns False if singular.

    ``form`` FORM_UNIFIED: the 9 x 9 system of eq. (28).  FORM_REDUCED:
    Sec. VI A for a directed (slip) phase -- tau2, tau3 eliminated, 7 x 7 --
    and Sec. VI B for sticking -- Kane's method, independent u1..u3, 3 x 3.
    Rows given by Python code always use the unified solve.
    """
    code = lpk[0]
    if form == FORM_REDUCED and (code == 1.0 or code == ROWS_FORMULA):
        # VI A: tau2 = -Z21 tau1, tau3 = -Z31 tau1 (eqs 56-57); the tau1 column
        # of X becomes X_i1 - X_i2 Z21 - X_i3 Z31 (eq. 55); 7 unknowns.
        z2, z3 = _direction(lpk, kin)
        for r in range(7):
            for c in range(7):
                A[r, c] = 0.0
        _mass_block(A, bpi)
        body_Q(y, o, bpi, g, x)
        for c in range(3):
            A[c, 6] = -kin[K_JW + c] + kin[K_JW + 3 + c] * z2 + kin[K_JW + 6 + c] * z3
        A[3, 6] = -1.0
        A[4, 6] = z2
        A[5, 6] = z3
        for c in range(3):
            A[6, c] = kin[K_JW + c]
        A[6, 3] = 1.0
        x[6] = -kin[K_BIAS]
        if not _gauss(A, x, np.int64(7)):
            return False
        t1 = x[6]
        x[7] = -z2 * t1
        x[8] = -z3 * t1
        return True
    if form == FORM_REDUCED and code == 0.0:
        # VI B: u4..u6 dependent, udot_v = -Jw udot_w - bias (step 2);
        # F = M udot_v - Q_v from the translational equations; the rotational
        # ones give (I + M Jw^T Jw) udot_w = Q_w - Jw^T (M bias + Q_v) (step 3).
        M = bpi[5]
        Q = x
        body_Q(y, o, bpi, g, Q)
        q0, q1, q2, q3 = Q[0], Q[1], Q[2], Q[3]
        r0 = M * kin[K_BIAS] + q3
        r1 = M * kin[K_BIAS + 1]
        r2 = M * kin[K_BIAS + 2]
        for i in range(3):
            for j in range(3):
                s = 0.0
                for k in range(3):
                    s += kin[K_JW + 3 * k + i] * kin[K_JW + 3 * k + j]
                A[i, j] = bpi[6 + 3 * i + j] + M * s
        x[0] = q0 - (kin[K_JW] * r0 + kin[K_JW + 3] * r1 + kin[K_JW + 6] * r2)
        x[1] = q1 - (kin[K_JW + 1] * r0 + kin[K_JW + 4] * r1 + kin[K_JW + 7] * r2)
        x[2] = q2 - (kin[K_JW + 2] * r0 + kin[K_JW + 5] * r1 + kin[K_JW + 8] * r2)
        if not _gauss(A, x, np.int64(3)):
            return False
        a0, a1, a2 = x[0], x[1], x[2]
        for r in range(3):  # step 4: dependent accelerations
            x[3 + r] = -(kin[K_JW + 3 * r] * a0 + kin[K_JW + 3 * r + 1] * a1
                         + kin[K_JW + 3 * r + 2] * a2) - kin[K_BIAS + r]
        x[6] = M * x[3] - q3  # step 5: tau = M udot_v - Q_v
        x[7] = M * x[4]
        x[8] = M * x[5]
        return True
    assemble_body(y, o, bpi, lpk, kin, g, A, x)
    return _gauss(A, x, np.int64(9))


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def quat_rate(y, o, gain, dy):
    """qdot = q (x) (0, omega) / 2 + gain (1 - |q|^2) q into dy[o:o+4]."""
    w, x, yy, z = y[o], y[o + 1], y[o + 2], y[o + 3]
    p, r, s = y[o + 4], y[o + 5], y[o + 6]
    k = gain * (1.0 - (w * w + x * x + yy * yy + z * z))
    dy[o] = 0.5 * (-x * p - yy * r - z * s) + k * w
    dy[o + 1] = 0.5 * (w * p + yy * s - z * r) + k * x
    dy[o + 2] = 0.5 * (w * r - x * s + z * p) + k * yy
    dy[o + 3] = 0.5 * (w * s + x * r - yy * p) + k * z


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def kin_all(y, bp, sp, beta, kin):
    """Kinematics of every contact (kin, nb x KIN_SIZE)."""
    for i in range(bp.shape[0]):
        contact_kin(y, BODY_STATES * i, bp[i], beta, sp[i], kin[i])


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def solve_all(y, bp, lp, kin, g, form, x):
    """[udot; tau] (x, nb x 9) of every body from its kinematics.

    Returns 0, or 1 + the index of the first body whose system is singular."""
    A = np.empty((9, 9))
    for i in range(bp.shape[0]):
        if not solve_body(y, BODY_STATES * i, bp[i], lp[i], kin[i], g, form, x[i], A):
            return i + 1
    return 0


@njit(cache=True, no_cfunc_wrapper=True)
def evaluate(y, bp, lp, sp, g, beta, form, kin, x):
    """Kinematics (kin, nb x KIN_SIZE) and [udot; tau] (x, nb x 9) of every body.

    Returns 0, or 1 + the index of the first body whose system is singular."""
    kin_all(y, bp, sp, beta, kin)
    return solve_all(y, bp, lp, kin, g, form, x)


@njit(cache=True, no_cfunc_wrapper=True)
def rhs(y, bp, lp, sp, g, beta, qgain, form, dy, kin, x):
    """State derivative into dy (layout of multifric.system); kin, x are scratch.

    Returns 0; 1 + i if body i's system is singular; -1 if dy is not finite."""
    err = evaluate(y, bp, lp, sp, g, beta, form, kin, x)
    if err:
        return err
    return finish_rhs(y, kin, x, qgain, dy)


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def finish_rhs(y, kin, x, qgain, dy):
    """dy from the solved x (see :func:`rhs`)."""
    nb = kin.shape[0]
    for i in range(nb):
        o = BODY_STATES * i
        quat_rate(y, o, qgain, dy)
        for j in range(6):
            dy[o + 4 + j] = x[i, j]
        dy[o + 10] = y[o + 8]
        dy[o + 11] = y[o + 9]
        dy[BODY_STATES * nb + i] = -(x[i, 7] * kin[i, K_VC + 1] + x[i, 8] * kin[i, K_VC + 2])
    for j in range(dy.shape[0]):
        if not math.isfinite(dy[j]):
            return -1
    return 0
