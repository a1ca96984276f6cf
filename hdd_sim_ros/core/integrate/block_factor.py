"""Factorizations of the Newmark effective matrix with time-varying bearing blocks.

The effective matrix of a Newmark step (dissertation eq. 2.55a) is

    A(t) = A0 + P B(t) P^T,    A0 = M + gamma dt C + beta dt^2 K,
    B(t) = gamma dt C_v(t) + beta dt^2 K_v(t)  on the m coupled DOFs ``vdofs``,

with ``P`` the (n, m) identity columns at ``vdofs``.  Only the bearing blocks
change in time (dissertation section 2.4.2).  This module holds the kernels that
solve ``A(t) x = b`` exactly without refactoring the whole matrix:

1. :class:`LUFactor` factors a constant matrix once (dense LAPACK or SuperLU with
   a symmetric, fill-reducing ordering on the diagonally scaled matrix).
2. A *varying method* binds the constant factorization for one dt and, per step,
   forms a small dense (m, m) core from ``B(t)``:

   * :class:`WoodburyUpdate` -- factor ``A0`` once; per step
     ``x = y - Z (I + B S)^-1 B y[vdofs]`` with ``y = A0^-1 b``,
     ``Z = A0^-1 P``, ``S = P^T Z`` (low-rank update; ``B`` may be singular).
   * :class:`SchurBlockFactor` -- the block factorization of eq. 2.58 in its
     two-block form: with the varying DOFs ordered last,
     ``A = [[A11, A12], [A21, A22(t)]]``; ``A11`` is factored once and
     ``S0 = A22 - A21 A11^-1 A12`` formed once, then per step only the dense
     Schur complement ``S(t) = S0 + B(t)`` is factored (eq. 2.58: L11, U11, U12,
     L21 once; L22 U22 = A22 - L21 U12 per step).

Both methods split a solve into ``pre(b)`` (the sparse solve with the constant
factor, cacheable for fixed right-hand sides such as compliance columns) and
``post(pre, core)`` (O(n m) dense work plus one (m, m) solve).  They agree to
round-off; :data:`VARYING_METHODS` is the registry ``NewmarkSolver`` chooses from.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg.lapack as lapack
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = [
    "DENSE_LIMIT",
    "DENSE_FILL",
    "LUFactor",
    "WoodburyUpdate",
    "SchurBlockFactor",
    "VARYING_METHODS",
    "auto_varying_method",
    "solve_core",
]

DENSE_LIMIT = 200
"""Matrices with at most this many rows use dense LAPACK LU (lowest call overhead)."""

DENSE_FILL = 0.25
"""A sparse LU whose L + U holds more than this fraction of n^2 entries is replaced by dense LU.

Measured by ``bench/structure_step.py`` on the 852-DOF drive: SuperLU's solve costs
about 2 ns per factor entry, dense getrs about 0.5 ns per entry of n^2, so dense wins
above roughly a quarter of n^2."""

_PIVOT_THRESH = 0.01
"""SuperLU threshold pivoting on the diagonally scaled matrix: keep the diagonal pivot
unless it is below 1 % of its column (never, for M + gamma dt C + beta dt^2 K with a
positive definite symmetric part), so the symmetric fill-reducing order is kept."""

_gesv = lapack.get_lapack_funcs("gesv", (np.zeros((1, 1)),))


def solve_core(core: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve the small dense system ``core x = rhs`` (LAPACK gesv, partial pivoting).

    Parameters
    ----------
    core : (m, m) ndarray
        Not modified.
    rhs : (m,) or (m, k) ndarray
    """
    _, _, x, info = _gesv(core, rhs)
    if info != 0:
        raise ValueError(
            "effective matrix with the time-varying blocks is singular; "
            "check the TimeVaryingBlock coefficients"
        )
    return x


class LUFactor:
    """LU factorization of a constant square matrix, chosen by size and fill.

    Parameters
    ----------
    mat : sparse or dense (n, n)
    what : str
        Name used in the error raised when ``mat`` is singular.
    dense : bool, optional
        Force dense (True) or sparse (False); default: dense for
        ``n <= DENSE_LIMIT`` or when the sparse factors fill more than
        ``DENSE_FILL n^2``.

    Notes
    -----
    The sparse path factors ``D mat D``, ``D = diag(|mat_ii|)^-1/2``, with SuperLU
    in symmetric mode (``MMD_AT_PLUS_A`` ordering, diagonal pivots preferred).
    Mass, damping and stiffness entries of translations and rotations differ by
    orders of magnitude; without the scaling threshold pivoting leaves the
    diagonal and the fill triples.  On the 852-DOF drive model this gives
    L + U = 65 k entries instead of 144 k (default COLAMD) and halves the solve.
    """

    __slots__ = ("n", "dense", "_lu", "_piv", "_getrs", "_splu", "_scale")

    def __init__(self, mat, what: str, dense: bool | None = None):
        n = mat.shape[0]
        self.n = n
        if dense is None and n <= DENSE_LIMIT:
            dense = True
        if not dense:
            csc = sp.csc_matrix(mat, dtype=float)
            diag = np.abs(csc.diagonal())
            if np.all(diag > 0.0):
                scale = 1.0 / np.sqrt(diag)
                D = sp.diags(scale)
                scaled = sp.csc_matrix(D @ csc @ D)
            else:
                scale, scaled = None, csc
            try:
                splu = spla.splu(scaled, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=_PIVOT_THRESH,
                                 options=dict(SymmetricMode=True))
            except RuntimeError as exc:
                raise ValueError(f"{what} is singular ({exc})") from None
            if dense is None and splu.L.nnz + splu.U.nnz > DENSE_FILL * n * n:
                dense = True
            else:
                dense = False
                self._splu, self._scale = splu, scale
        self.dense = bool(dense)
        if self.dense:
            arr = np.array(mat.toarray() if sp.issparse(mat) else mat, dtype=float, order="F")
            getrf, getrs = lapack.get_lapack_funcs(("getrf", "getrs"), (arr,))
            lu, piv, info = getrf(arr, overwrite_a=True)
            if info != 0:
                raise ValueError(f"{what} is singular (LAPACK getrf info = {info})")
            self._lu, self._piv, self._getrs = lu, piv, getrs

    @property
    def fill(self) -> int:
        """Stored entries of the factors (n^2 when dense)."""
        if self.dense:
            return self.n * self.n
        return int(self._splu.L.nnz + self._splu.U.nnz)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Return ``mat^-1 rhs`` for rhs (n,) or (n, k); rhs is not modified."""
        if self.dense:
            x, info = self._getrs(self._lu, self._piv, rhs)
            if info != 0:  # pragma: no cover - getrs only fails on bad arguments
                raise ValueError(f"LAPACK getrs failed (info = {info})")
            return x
        s = self._scale
        if s is None:
            return self._splu.solve(rhs)
        if rhs.ndim == 1:
            return s * self._splu.solve(s * rhs)
        return s[:, None] * self._splu.solve(s[:, None] * rhs)


def _identity_columns(n: int, idx: np.ndarray) -> np.ndarray:
    P = np.zeros((n, idx.size))
    P[idx, np.arange(idx.size)] = 1.0
    return P


class WoodburyUpdate:
    """Exact low-rank update of a factored ``A0`` by ``P B P^T`` (Woodbury identity).

    ``(A0 + P B P^T)^-1 = A0^-1 - Z (I + B S)^-1 B P^T A0^-1`` with
    ``Z = A0^-1 P`` (n, m) and ``S = P^T Z`` (m, m), both formed once.  ``B`` is
    never inverted, so singular or zero bearing blocks are fine; ``A0`` may be
    unsymmetric (gyroscopic damping).

    Parameters
    ----------
    A0 : sparse or dense (n, n)
        Constant part of the effective matrix.
    vdofs : (m,) int ndarray
        Sorted DOFs the time-varying blocks touch.
    what : str
        Name of ``A0`` in singularity errors.
    dense : bool, optional
        Factor kind, as for :class:`LUFactor`.
    """

    name = "woodbury"

    def __init__(self, A0, vdofs: np.ndarray, what: str, dense: bool | None = None):
        self.lu = LUFactor(A0, what, dense)
        self.vdofs = vdofs
        self.Z = self.lu.solve(_identity_columns(A0.shape[0], vdofs))
        self.S = np.ascontiguousarray(self.Z[vdofs, :])
        self._eye = np.eye(vdofs.size)

    def core(self, B: np.ndarray) -> np.ndarray:
        """Per-step core ``I + B S`` (m, m) for the block matrix ``B`` (m, m)."""
        return self._eye + B @ self.S

    def pre(self, rhs: np.ndarray) -> np.ndarray:
        """Constant-factor part of a solve: ``A0^-1 rhs``."""
        return self.lu.solve(rhs)

    def post(self, y: np.ndarray, B: np.ndarray, core: np.ndarray) -> np.ndarray:
        """Finish the solve from ``y = pre(rhs)``: ``y - Z core^-1 B y[vdofs]``."""
        return y - self.Z @ solve_core(core, B @ y[self.vdofs])

    def rows(self, y: np.ndarray, B: np.ndarray, core: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Rows ``idx`` of ``post(y, B, core)`` without forming all n rows."""
        return y[idx] - self.Z[idx] @ solve_core(core, B @ y[self.vdofs])


class SchurBlockFactor:
    """Two-block factorization of eq. 2.58 with the varying DOFs ordered last.

    ``A = [[A11, A12], [A21, A22 + B(t)]]`` (rest = DOFs without bearing terms,
    then ``vdofs``).  Once per dt: LU of ``A11``, ``W = A11^-1 A12`` (n-m, m) and
    ``S0 = A22 - A21 W`` (m, m).  Per step: ``S(t) = S0 + B(t)``;
    ``x2 = S^-1 (b2 - A21 A11^-1 b1)``, ``x1 = A11^-1 b1 - W x2``.

    ``A11`` is factored embedded in the full ordering -- rows and columns of
    ``vdofs`` replaced by identity -- so that ``A11^-1 b1`` is one solve of the
    full-length right-hand side with no gather or scatter of the n-m rest
    entries; only the m entries of ``vdofs`` are overwritten afterwards.

    Parameters
    ----------
    A0 : sparse or dense (n, n)
        Constant part of the effective matrix.
    vdofs : (m,) int ndarray
        Sorted DOFs the time-varying blocks touch.
    what : str
        Name of ``A0`` in singularity errors.
    dense : bool, optional
        Factor kind, as for :class:`LUFactor`.
    """

    name = "block"

    def __init__(self, A0, vdofs: np.ndarray, what: str, dense: bool | None = None):
        n = A0.shape[0]
        A = sp.csr_matrix(A0, dtype=float)
        is_v = np.zeros(n, dtype=bool)
        is_v[vdofs] = True
        keep = sp.diags((~is_v).astype(float))
        # A11 embedded: zero the vdofs rows/columns, unit diagonal there
        A11e = keep @ A @ keep + sp.diags(is_v.astype(float))
        A11e.eliminate_zeros()
        self.lu = LUFactor(A11e, f"{what} without the bearing DOFs (block A11)", dense)
        self.vdofs = vdofs
        A12 = (A[:, vdofs].toarray()) * (~is_v)[:, None]      # (n, m), zero on vdofs rows
        A21 = A[vdofs].toarray() * (~is_v)[None, :]            # (m, n), zero on vdofs columns
        W = self.lu.solve(A12)
        W[vdofs] = 0.0
        self.W = W
        self.S0 = A[vdofs][:, vdofs].toarray() - A21 @ W
        # A21 is sparse: keep only the columns of the DOFs coupled to the bearing DOFs
        self._cols = np.flatnonzero(np.any(A21 != 0.0, axis=0))
        self.A21 = np.ascontiguousarray(A21[:, self._cols])

    def core(self, B: np.ndarray) -> np.ndarray:
        """Per-step Schur complement ``S0 + B`` (m, m)."""
        return self.S0 + B

    def pre(self, rhs: np.ndarray) -> np.ndarray:
        """Constant-factor part: rest rows ``A11^-1 rhs_rest``, vdofs rows ``rhs_v``."""
        return self.lu.solve(rhs)

    def _x2(self, y: np.ndarray, core: np.ndarray) -> np.ndarray:
        return solve_core(core, y[self.vdofs] - self.A21 @ y[self._cols])

    def post(self, y: np.ndarray, B: np.ndarray, core: np.ndarray) -> np.ndarray:
        """Finish the solve from ``y = pre(rhs)``."""
        x2 = self._x2(y, core)
        x = y - self.W @ x2
        x[self.vdofs] = x2
        return x

    def rows(self, y: np.ndarray, B: np.ndarray, core: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Rows ``idx`` of ``post(y, B, core)`` without forming all n rows."""
        x2 = self._x2(y, core)
        out = y[idx] - self.W[idx] @ x2
        pos = np.searchsorted(self.vdofs, idx)
        pos = np.minimum(pos, self.vdofs.size - 1)
        hit = self.vdofs[pos] == idx
        out[hit] = x2[pos[hit]]
        return out


def auto_varying_method(n: int, m: int) -> str:
    """The varying method measured faster for n DOFs with m bearing DOFs.

    Per step, Woodbury forms ``B S`` (m^3) where the block form does a second
    (m, n) product ``A21 A11^-1 b`` (n m); otherwise both cost the same.  On the
    852-DOF drive model (``bench/structure_step.py``; blocks on m random DOFs)
    Woodbury was 1-3 % faster for m = 12 and 24, even at m = 48, and the block
    form 20 % faster at m = 96 and 7x at m = 192: Woodbury while ``m^2 < 4 n``.
    """
    return "woodbury" if m * m < 4 * n else "block"


VARYING_METHODS = {
    "woodbury": WoodburyUpdate,
    "block": SchurBlockFactor,
}
"""Registry of exact solvers for ``A0 + P B(t) P^T``: name -> class(A0, vdofs, what, dense)."""
