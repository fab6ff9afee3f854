"""Small dense linear algebra for the one-pose solvers: systems of 6 equations, 3 x 3
inverses and the lowest eigenvalue of a symmetric matrix, written into arrays the caller
gives (no allocation), so that a Newton iteration of one pose allocates nothing.
"""

from __future__ import annotations

import math

import numpy as np

from cablesag._core._jit import jit

# Jacobi sweeps of `lowest_eigenvalue` before it gives up (a 6 x 6 matrix needs 5 to 8).
JACOBI_SWEEPS = 50


@jit
def lu_solve(A, b, x, M):
    """x = A^-1 b for A (n, n) and b (n,) by Gaussian elimination with partial pivoting (as
    LAPACK's gesv). ``M`` (n, n) is work space (A is not changed); ``x`` may be ``b``.
    Returns False, x not written, where a pivot is exactly zero (A singular)."""
    n = A.shape[0]
    for i in range(n):
        for j in range(n):
            M[i, j] = A[i, j]
    for i in range(n):  # the right-hand side is carried in x
        x[i] = b[i]
    for k in range(n):
        p = k
        big = abs(M[k, k])
        for i in range(k + 1, n):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                p = i
        if not big != 0.0:  # (a NaN pivot counts as singular too)
            return False
        if p != k:
            for j in range(n):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            x[k], x[p] = x[p], x[k]
        inv = 1.0 / M[k, k]
        for i in range(k + 1, n):
            f = M[i, k] * inv
            if f != 0.0:
                for j in range(k + 1, n):
                    M[i, j] -= f * M[k, j]
                x[i] -= f * x[k]
    for k in range(n - 1, -1, -1):
        s = x[k]
        for j in range(k + 1, n):
            s -= M[k, j] * x[j]
        x[k] = s / M[k, k]
    return True


@jit
def solve_or_least_squares(A, b, x, M):
    """x = A^-1 b (`lu_solve`), or the minimum-norm least-squares solution pinv(A) b where A
    is singular (numpy's pinv: allocates, on that rare path only)."""
    if lu_solve(A, b, x, M):
        return
    P = np.linalg.pinv(np.ascontiguousarray(A))
    n = A.shape[0]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += P[i, j] * b[j]
        M[0, i] = s
    for i in range(n):
        x[i] = M[0, i]


@jit
def inverse3(E, out):
    """out = E^-1 for E (3, 3) by cofactors (NaN or inf where E is singular)."""
    a, b, c = E[0, 0], E[0, 1], E[0, 2]
    d, e, f = E[1, 0], E[1, 1], E[1, 2]
    g, h, k = E[2, 0], E[2, 1], E[2, 2]
    c00 = e * k - f * h
    c01 = f * g - d * k
    c02 = d * h - e * g
    inv = 1.0 / (a * c00 + b * c01 + c * c02)
    out[0, 0] = c00 * inv
    out[1, 0] = c01 * inv
    out[2, 0] = c02 * inv
    out[0, 1] = (c * h - b * k) * inv
    out[1, 1] = (a * k - c * g) * inv
    out[2, 1] = (b * g - a * h) * inv
    out[0, 2] = (b * f - c * e) * inv
    out[1, 2] = (c * d - a * f) * inv
    out[2, 2] = (a * e - b * d) * inv


@jit
def lowest_eigenvalue(S, M):
    """The smallest eigenvalue of the symmetric matrix S (n, n), by cyclic Jacobi rotations
    (accurate to rounding relative to the largest eigenvalue). ``M`` (n, n) is work space.
    NaN if S is not finite."""
    n = S.shape[0]
    norm = 0.0
    for i in range(n):
        for j in range(n):
            M[i, j] = S[i, j]
            norm += S[i, j] * S[i, j]
    if not math.isfinite(norm):
        return math.nan
    for _ in range(JACOBI_SWEEPS):
        off = 0.0
        for i in range(n):
            for j in range(i + 1, n):
                off += M[i, j] * M[i, j]
        if off <= 1e-32 * norm:
            break
        for p in range(n):
            for q in range(p + 1, n):
                apq = M[p, q]
                if apq == 0.0:
                    continue
                # the rotation that zeroes M[p, q] (Golub and Van Loan, Alg. 8.4.1)
                tau = (M[q, q] - M[p, p]) / (2.0 * apq)
                t = math.copysign(1.0, tau) / (abs(tau) + math.sqrt(1.0 + tau * tau))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = t * c
                for k in range(n):
                    mkp, mkq = M[k, p], M[k, q]
                    M[k, p] = c * mkp - s * mkq
                    M[k, q] = s * mkp + c * mkq
                for k in range(n):
                    mpk, mqk = M[p, k], M[q, k]
                    M[p, k] = c * mpk - s * mqk
                    M[q, k] = s * mpk + c * mqk
    low = M[0, 0]
    for i in range(1, n):
        low = min(low, M[i, i])
    return low
