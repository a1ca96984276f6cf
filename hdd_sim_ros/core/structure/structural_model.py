"""Structural model container and loaders for user-exported FE matrices.

A :class:`StructuralModel` holds the mass, damping and stiffness matrices of the
reduced drive structure, the shock influence vector and DOF names.

Sign and coordinate convention
------------------------------
Every DOF is a transverse displacement along z relative to the drive's base
(base-excitation formulation, see :mod:`hdd_sim_ros.core.integrate.newmark`):
``M u'' + C u' + K u = -M r a(t) + F_ext``.  ``r`` is 1 on every z-translation
DOF and 0 on rotational DOFs; ``a(t)`` is the base acceleration along +z, and +z
points from the head toward the disk surface it flies over.  SI units: kg, N s/m,
N/m (rotational DOFs: kg m^2, N m s/rad, N m/rad).

File formats
------------
``load_npz`` reads a NumPy ``.npz`` archive (``numpy.savez``) with arrays

* ``M``, ``K`` (required) and ``C`` (optional, zero if absent), each either a dense
  (n, n) array, or in coordinate form as three 1-D arrays ``<name>_row``,
  ``<name>_col``, ``<name>_val`` (n then taken from ``dof_names``);
* ``r`` (required, (n,)): the shock influence vector is never guessed, because a
  model with rotational DOFs needs zeros there;
* ``dof_names`` (required, (n,) strings);
* ``description`` (optional, a 0-d string array).

``load_matrix_market`` reads a spec (the parsed YAML that sits beside ``.mtx``
files written with ``scipy.io.mmwrite`` or an FE tool), keys ``M``, ``K``, ``C``
(optional), ``r``, ``dof_names``, ``description`` (optional).
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import scipy.io
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = [
    "StructuralModel",
    "load_npz",
    "load_matrix_market",
    "rayleigh_damping",
    "rayleigh_coefficients",
    "modal_frequencies_hz",
    "SYMMETRY_RTOL",
    "MATRIX_MARKET_KEYS",
]

SYMMETRY_RTOL = 1e-8
"""Allowed ``max|A - A^T| / max|A|`` for M and K (ASCII FE exports carry ~1e-9 noise)."""

MATRIX_MARKET_KEYS = ("M", "K", "C", "r", "dof_names", "description")
"""Valid keys of a Matrix Market model spec."""

_DENSE_EIG_LIMIT = 400  # models up to this size use dense scipy.linalg.eigh


def _name_list(names: Sequence[str], limit: int = 20) -> str:
    names = list(names)
    shown = ", ".join(repr(n) for n in names[:limit])
    if len(names) > limit:
        shown += f", ... ({len(names) - limit} more)"
    return shown


def _to_csr(mat, name: str) -> sp.csr_matrix:
    if sp.issparse(mat):
        out = sp.csr_matrix(mat, dtype=float)
    else:
        arr = np.asarray(mat)
        if arr.dtype.kind not in "biuf":
            raise ValueError(f"{name} must be a real numeric matrix, got dtype {arr.dtype}")
        arr = arr.astype(float)
        if arr.ndim != 2:
            raise ValueError(f"{name} must be a 2-D (n, n) matrix, got shape {arr.shape}")
        out = sp.csr_matrix(arr)
    out.sum_duplicates()
    out.eliminate_zeros()
    return out


def _asymmetry(mat: sp.csr_matrix) -> float:
    scale = abs(mat).max() if mat.nnz else 0.0
    if scale == 0.0:
        return 0.0
    diff = mat - mat.T
    return (abs(diff).max() if diff.nnz else 0.0) / scale


@dataclass(frozen=True, eq=False)
class StructuralModel:
    """Linear structural model ``M u'' + C u' + K u = -M r a(t) + F_ext``.

    Attributes
    ----------
    M, C, K : scipy.sparse.csr_matrix, shape (n, n)
        Mass (kg), damping (N s/m) and stiffness (N/m) matrices.  M and K must be
        symmetric within :data:`SYMMETRY_RTOL`; C may be unsymmetric (gyroscopic).
    r : ndarray, shape (n,)
        Shock influence vector (1 on z-translation DOFs, 0 on rotations).
    dof_names : tuple of str, length n
        Unique, non-empty DOF names.
    description : str
        Free text: where the model came from.

    Notes
    -----
    Inputs are converted to float csr matrices / read-only arrays and validated on
    construction; every failure raises ValueError naming the array and the fix.
    """

    M: sp.csr_matrix
    C: sp.csr_matrix
    K: sp.csr_matrix
    r: np.ndarray
    dof_names: tuple
    description: str = ""

    def __post_init__(self):
        M = _to_csr(self.M, "M")
        n = M.shape[0]
        if M.shape != (n, n) or n == 0:
            raise ValueError(f"M must be square and non-empty, got shape {M.shape}")
        C = self.C
        if C is None:
            C = sp.csr_matrix((n, n))
        C = _to_csr(C, "C")
        K = _to_csr(self.K, "K")
        for name, mat in (("C", C), ("K", K)):
            if mat.shape != (n, n):
                raise ValueError(f"{name} has shape {mat.shape}, expected ({n}, {n}) to match M")
        for name, mat in (("M", M), ("C", C), ("K", K)):
            if not np.all(np.isfinite(mat.data)):
                raise ValueError(f"{name} contains NaN or inf entries; fix the model export")
        for name, mat in (("M", M), ("K", K)):
            asym = _asymmetry(mat)
            if asym > SYMMETRY_RTOL:
                raise ValueError(
                    f"{name} is not symmetric: max|{name} - {name}^T| / max|{name}| = {asym:.3g} "
                    f"> {SYMMETRY_RTOL:g}; export the full symmetric matrix (or symmetrize it as "
                    f"0.5 ({name} + {name}^T) if the asymmetry is round-off)"
                )
        diag = M.diagonal()
        bad = np.flatnonzero(~(diag > 0.0))
        names_in = self.dof_names
        if isinstance(names_in, (str, bytes)) or names_in is None:
            raise ValueError("dof_names must be a sequence of str (one per DOF), not a single string")
        names = tuple(names_in)
        if len(names) != n:
            raise ValueError(f"dof_names has {len(names)} entries, expected {n} (one per DOF of M)")
        for i, nm in enumerate(names):
            if not isinstance(nm, str) or not nm.strip():
                raise ValueError(f"dof_names[{i}] = {nm!r} must be a non-empty str")
        if len(set(names)) != n:
            seen, dups = set(), []
            for nm in names:
                if nm in seen and nm not in dups:
                    dups.append(nm)
                seen.add(nm)
            raise ValueError(f"dof_names must be unique; duplicated: {_name_list(dups)}")
        if bad.size:
            raise ValueError(
                f"M must have a positive diagonal (every DOF needs mass); non-positive at "
                f"{_name_list([names[i] for i in bad])}"
            )
        r = np.array(self.r, dtype=float, copy=True)
        if r.ndim != 1 or r.shape[0] != n:
            raise ValueError(f"r has shape {r.shape}, expected ({n},): one influence entry per DOF")
        if not np.all(np.isfinite(r)):
            raise ValueError("r contains NaN or inf entries")
        r.setflags(write=False)
        if not isinstance(self.description, str):
            raise ValueError(f"description must be a str, got {type(self.description).__name__}")
        object.__setattr__(self, "M", M)
        object.__setattr__(self, "C", C)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "r", r)
        object.__setattr__(self, "dof_names", names)

    @property
    def n(self) -> int:
        """Number of DOFs."""
        return self.M.shape[0]

    def index(self, name: str) -> int:
        """Index of DOF ``name``; ValueError lists valid names if unknown."""
        try:
            return self.dof_names.index(name)
        except ValueError:
            raise ValueError(
                f"unknown DOF name {name!r}; valid names: {_name_list(self.dof_names)}"
            ) from None

    def with_damping(self, C) -> "StructuralModel":
        """Copy of this model with damping matrix ``C``."""
        return StructuralModel(self.M, C, self.K, self.r, self.dof_names, self.description)


# --------------------------------------------------------------------- loaders
def _npz_matrix(data, files, name: str, n: int | None, path, required: bool):
    if name in files:
        return np.asarray(data[name])
    trip = [f"{name}_row", f"{name}_col", f"{name}_val"]
    present = [t for t in trip if t in files]
    if len(present) == 3:
        if n is None:
            raise ValueError(f"{path}: {name} in coordinate form needs dof_names to fix n")
        row = np.asarray(data[trip[0]])
        col = np.asarray(data[trip[1]])
        val = np.asarray(data[trip[2]], dtype=float)
        if not (row.ndim == col.ndim == val.ndim == 1 and row.size == col.size == val.size):
            raise ValueError(f"{path}: {', '.join(trip)} must be 1-D arrays of equal length")
        if row.size and (row.min() < 0 or col.min() < 0 or row.max() >= n or col.max() >= n):
            raise ValueError(f"{path}: {name}_row/{name}_col indices out of range for n = {n} DOFs")
        return sp.coo_matrix((val, (row.astype(np.intp), col.astype(np.intp))), shape=(n, n))
    if present:
        missing = [t for t in trip if t not in files]
        raise ValueError(f"{path}: {name} in coordinate form is missing {', '.join(missing)}")
    if required:
        raise ValueError(
            f"{path}: missing array {name!r} (dense (n, n) or {name}_row/{name}_col/{name}_val); "
            f"found arrays: {_name_list(sorted(files))}"
        )
    return None


def load_npz(path) -> StructuralModel:
    """Load a :class:`StructuralModel` from a ``.npz`` archive (format in module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The archive.

    Raises
    ------
    ValueError
        Missing file, not an npz archive, missing array (named, with the arrays
        found), wrong shapes, or any model validation failure.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"structural model file {str(path)!r} does not exist; check the path")
    try:
        data = np.load(path, allow_pickle=False)
    except Exception as exc:  # noqa: BLE001 - re-raised as ValueError with context
        raise ValueError(f"{path} is not a valid .npz archive ({type(exc).__name__}: {exc})") from None
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise ValueError(f"{path} holds a single array, not an .npz archive; save it with numpy.savez")
    with data:
        files = set(data.files)
        try:
            for key in ("r", "dof_names"):
                if key not in files:
                    raise ValueError(
                        f"{path}: missing array {key!r}; found arrays: {_name_list(sorted(files))}"
                    )
            names = np.asarray(data["dof_names"])
            if names.ndim != 1 or names.dtype.kind not in "US":
                raise ValueError(f"{path}: dof_names must be a 1-D array of strings, got {names.dtype} {names.shape}")
            names = tuple(str(x) if names.dtype.kind == "U" else x.decode() for x in names)
            n = len(names)
            M = _npz_matrix(data, files, "M", n, path, True)
            K = _npz_matrix(data, files, "K", n, path, True)
            C = _npz_matrix(data, files, "C", n, path, False)
            r = np.asarray(data["r"])
            desc = f"loaded from {path.name}"
            if "description" in files:
                d = np.asarray(data["description"])
                if d.ndim != 0 or d.dtype.kind not in "US":
                    raise ValueError(f"{path}: description must be a 0-d string array")
                desc = str(d)
        except ValueError as exc:
            if str(exc).startswith(str(path)):
                raise
            raise ValueError(f"{path}: {exc}") from None
    for name, mat in (("M", M), ("K", K), ("C", C)):
        if mat is not None and not sp.issparse(mat) and mat.shape != (n, n):
            raise ValueError(f"{path}: {name} has shape {mat.shape}, expected ({n}, {n}) to match dof_names")
    if r.shape != (n,):
        raise ValueError(f"{path}: r has shape {r.shape}, expected ({n},) to match dof_names")
    try:
        return StructuralModel(M, C, K, r, names, desc)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def _resolve(base_dir: Path, value, key: str) -> Path:
    if not isinstance(value, (str, os.PathLike)):
        raise ValueError(f"spec[{key!r}] must be a file name (str), got {type(value).__name__}")
    p = Path(value)
    if not p.is_absolute():
        p = base_dir / p
    if not p.is_file():
        raise ValueError(f"spec[{key!r}]: file {str(p)!r} does not exist; paths are relative to {str(base_dir)!r}")
    return p


def _mmread(path: Path, key: str):
    try:
        return scipy.io.mmread(str(path))
    except Exception as exc:  # noqa: BLE001
        raise ValueError(f"spec[{key!r}]: {path} is not a readable Matrix Market file ({exc})") from None


def load_matrix_market(spec: Mapping, base_dir) -> StructuralModel:
    """Build a :class:`StructuralModel` from a Matrix Market spec.

    Parameters
    ----------
    spec : mapping
        Parsed YAML with keys (see :data:`MATRIX_MARKET_KEYS`):

        * ``M``, ``K`` (required), ``C`` (optional, zero if absent): ``.mtx`` file
          names relative to ``base_dir`` (kg, N/m, N s/m);
        * ``r`` (required): a ``.mtx`` file (array or coordinate, n entries) or a
          list of n numbers;
        * ``dof_names`` (required): a list of n str, or a text file with one name
          per line (blank lines and lines starting with ``#`` ignored);
        * ``description`` (optional): str.
    base_dir : str or os.PathLike
        Directory the relative file names are resolved against.
    """
    if not isinstance(spec, Mapping):
        raise ValueError(f"matrix market spec must be a mapping, got {type(spec).__name__}")
    unknown = sorted(set(spec) - set(MATRIX_MARKET_KEYS), key=str)
    if unknown:
        raise ValueError(
            f"unknown key(s) {_name_list(unknown)} in matrix market spec; valid keys: {_name_list(MATRIX_MARKET_KEYS)}"
        )
    for key in ("M", "K", "r", "dof_names"):
        if key not in spec:
            raise ValueError(
                f"matrix market spec is missing required key {key!r}; valid keys: {_name_list(MATRIX_MARKET_KEYS)}"
            )
    base_dir = Path(base_dir)
    mats = {}
    for key in ("M", "K", "C"):
        if key in spec and spec[key] is not None:
            m = _mmread(_resolve(base_dir, spec[key], key), key)
            mats[key] = m
        else:
            mats[key] = None
    r_spec = spec["r"]
    if isinstance(r_spec, (list, tuple)):
        try:
            r = np.array(r_spec, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("spec['r'] list must contain numbers only") from None
    else:
        rm = _mmread(_resolve(base_dir, r_spec, "r"), "r")
        r = rm.toarray() if sp.issparse(rm) else np.asarray(rm, dtype=float)
        if r.ndim != 2 or 1 not in r.shape:
            raise ValueError(f"spec['r']: matrix market file must hold a vector (n x 1), got shape {r.shape}")
        r = r.ravel()
    names_spec = spec["dof_names"]
    if isinstance(names_spec, (list, tuple)):
        names = tuple(names_spec)
    else:
        p = _resolve(base_dir, names_spec, "dof_names")
        lines = p.read_text(encoding="utf-8").splitlines()
        names = tuple(s.strip() for s in lines if s.strip() and not s.strip().startswith("#"))
    desc = spec.get("description")
    if desc is None:
        desc = f"matrix market model in {base_dir}"
    if not isinstance(desc, str):
        raise ValueError("spec['description'] must be a str")
    n = len(names)
    for key in ("M", "K", "C"):
        m = mats[key]
        if m is not None and m.shape != (n, n):
            raise ValueError(f"spec[{key!r}]: matrix has shape {m.shape}, expected ({n}, {n}) to match dof_names")
    if r.shape != (n,):
        raise ValueError(f"spec['r'] has {r.size} entries, expected {n} to match dof_names")
    return StructuralModel(mats["M"], mats["C"], mats["K"], r, names, desc)


# ------------------------------------------------------------- model helpers
def rayleigh_coefficients(zeta1: float, f1_hz: float, zeta2: float, f2_hz: float):
    """Rayleigh coefficients ``(alpha (1/s), beta (s))`` of :func:`rayleigh_damping`.

    Solves ``zeta_i = alpha / (2 w_i) + beta w_i / 2`` for ``w_i = 2 pi f_i``
    (modal damping ratio of ``C = alpha M + beta K``, dissertation eq. 2.11).
    """
    for name, val in (("zeta1", zeta1), ("zeta2", zeta2)):
        if not (np.isfinite(val) and val >= 0.0):
            raise ValueError(f"{name} must be a finite damping ratio >= 0, got {val!r}")
    for name, val in (("f1_hz", f1_hz), ("f2_hz", f2_hz)):
        if not (np.isfinite(val) and val > 0.0):
            raise ValueError(f"{name} must be a finite frequency > 0 Hz, got {val!r}")
    if f1_hz == f2_hz:
        raise ValueError("f1_hz and f2_hz must differ to fix both Rayleigh coefficients")
    w1, w2 = 2.0 * np.pi * f1_hz, 2.0 * np.pi * f2_hz
    A = np.array([[0.5 / w1, 0.5 * w1], [0.5 / w2, 0.5 * w2]])
    alpha, beta = np.linalg.solve(A, np.array([zeta1, zeta2], dtype=float))
    return float(alpha), float(beta)


def rayleigh_damping(M, K, zeta1: float, f1_hz: float, zeta2: float, f2_hz: float):
    """Proportional damping ``C = alpha M + beta K`` (dissertation eq. 2.11).

    The modal damping ratio of proportional damping is
    ``zeta(w) = alpha / (2 w) + beta w / 2``; alpha and beta are chosen so that
    ``zeta(2 pi f1) = zeta1`` and ``zeta(2 pi f2) = zeta2`` (the reference uses 2 %
    at 10 Hz and 50 kHz).  Between f1 and f2 the ratio is below the targets,
    outside it rises.

    Parameters
    ----------
    M, K : sparse or dense (n, n)
        Mass (kg) and stiffness (N/m) matrices.
    zeta1, zeta2 : float
        Target damping ratios (dimensionless, >= 0).
    f1_hz, f2_hz : float
        Frequencies (Hz), positive and distinct.

    Returns
    -------
    C : csr_matrix if M or K is sparse, else ndarray, shape (n, n)
        Damping matrix (N s/m).
    """
    alpha, beta = rayleigh_coefficients(zeta1, f1_hz, zeta2, f2_hz)
    if sp.issparse(M) or sp.issparse(K):
        return sp.csr_matrix(alpha * sp.csr_matrix(M, dtype=float) + beta * sp.csr_matrix(K, dtype=float))
    return alpha * np.asarray(M, dtype=float) + beta * np.asarray(K, dtype=float)


def modal_frequencies_hz(model: StructuralModel, count: int) -> np.ndarray:
    """Lowest ``count`` undamped natural frequencies (Hz) of ``K phi = w^2 M phi``.

    Dense ``scipy.linalg.eigh`` for models up to 400 DOFs, otherwise
    ``scipy.sparse.linalg.eigsh`` in shift-invert mode about a small negative shift
    (so a singular K, e.g. a free-floating part, is handled).  Rigid-body modes
    are reported as 0 Hz.

    Returns
    -------
    ndarray, shape (count,)
        Ascending frequencies in Hz.
    """
    if not isinstance(model, StructuralModel):
        raise ValueError(f"model must be a StructuralModel, got {type(model).__name__}")
    n = model.n
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 1 <= count <= n:
        raise ValueError(f"count must be an integer in 1..{n} (the number of DOFs), got {count!r}")
    if n <= _DENSE_EIG_LIMIT or count >= n - 1:
        w2 = scipy.linalg.eigh(model.K.toarray(), model.M.toarray(), eigvals_only=True,
                               subset_by_index=(0, count - 1))
    else:
        # shift: a small fraction of the smallest K/M diagonal ratio, negative
        ratio = model.K.diagonal() / model.M.diagonal()
        sigma = -1e-6 * max(float(np.min(np.abs(ratio[ratio != 0]))) if np.any(ratio != 0) else 1.0, 1e-12)
        w2 = spla.eigsh(model.K.tocsc(), k=count, M=model.M.tocsc(), sigma=sigma, which="LM",
                        return_eigenvectors=False)
    w2 = np.sort(np.real(w2))
    return np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
