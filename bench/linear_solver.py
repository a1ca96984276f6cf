#!/usr/bin/env python3
"""Benchmark: the linear solver of the local mesh's Newton steps (issue 12: sparse LU or multigrid, by measurement).

    .venv/bin/python bench/linear_solver.py [--slider FILE] [--spec 257,1,0.02,pressure] [--repeat 3]

Flies the design on the local adaptive mesh (default: the femto at the spec that reaches
0.5 % of its converged FH, ``bench/air_bearing.py --compare``), rebuilds the final mesh's
Reynolds system (:class:`.local_assembly.LocalSetup`, scheme tvd) and its Jacobian at the
solution, and solves J x = b (b random) with each candidate, printing the set-up time
(factor or multigrid hierarchy), the time of one solve to a relative residual of 1e-6 and
the GMRES iterations:

* ``SuperLU MMD(A^T+A)``: what :func:`.equation.factor_solve` does (minimum degree on
  A^T + A, diagonal pivots), and ``SuperLU COLAMD`` (partial pivoting, its fallback);
* ``GMRES + power-law LU``: the LU of the first-order (power-law flux, 5-point-like)
  Jacobian of the same mesh as the preconditioner of the tvd one (less fill);
* ``pyamg SA`` / ``pyamg AIR`` (if pyamg is installed; not a dependency: ``pip install
  pyamg==5.4.1``): smoothed aggregation for nonsymmetric matrices, and approximate ideal
  restriction (built for advection-dominated problems), as GMRES preconditioners.

A Newton step of the coupled Newton costs one set-up and ~1-10 solves (chord and GMRES
steps reuse the set-up), so a candidate wins if set-up + a few solves is below the LU's.
Measured on the femto (257 / 1, 27k unknowns, 190k nonzeros, this 2-core machine, best of
3): SuperLU MMD factor 0.14 s, solve 4.4 ms (COLAMD 0.18 s, 8 ms); the power-law LU 0.11 s
but 18 GMRES iterations (0.10 s) per solve; pyamg SA set-up 0.15 s and 32 iterations
(0.13 s); AIR set-up 0.36 s and 18 iterations (0.09 s). A Newton step's few solves at
4.4 ms each keep the sparse LU: every multigrid candidate costs about one LU to set up and
20-30 LU solves per solve.

Sparse direct solvers outside scipy (measured only, if installed: ``core/`` is numpy/scipy
only, DESIGN.md): MKL Pardiso (``pip install pypardiso==0.4.7 mkl==2026.2.2``, 230 MB,
Intel's licence) and UMFPACK (``pip install cvxopt==1.3.3``, GPL). Measured 2026-12-25 on
the femto's system (medians of 8, interleaved): SuperLU 130 ms per LU with the kept ordering
(136 ms with MMD) and 4.3 ms per solve; Pardiso 138 ms for analysis and factorization and
50 ms for a refactorization on its kept analysis, 4.5 ms per solve with its iterative
refinement off (``iparm(8) = 0``; pypardiso's default of two steps makes it 9.6 ms);
UMFPACK 81 ms numeric (21 ms symbolic, once) and 12 ms per solve. A flight's final mesh
needs one new pattern's LU, one refactorization and ~45 solves: ~0.46 s with SuperLU, ~0.39
s with Pardiso at best (the refactorization), ~0.7 s with UMFPACK. So no direct solver on
PyPI buys more than ~0.1 s of the femto's ~1 s.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy (bench/air_bearing.py)

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import scipy.sparse.linalg as spla  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.airbearing.reynolds.equation import DIAGONAL_PIVOTS  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients  # noqa: E402
from hdd_sim_ros.core.airbearing.steady import local_flight  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case, solver_settings  # noqa: E402

FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"
RTOL = 1e-6
MAX_CYCLES = 10
"""GMRES restart cycles (of 50 iterations) before a candidate counts as not converged."""


def final_jacobians(case, spec):
    """(tvd Jacobian, power-law Jacobian) of the local flight's final mesh at its solution."""
    n, levels, ratio, criterion = spec.split(",")
    local = dataclasses.replace(case, solver={**solver_settings(case), "grid": "local", "levels": int(levels),
                                              "ratio": float(ratio), "criterion": criterion})
    r = fly_case(local, grid=(int(n), int(n)), scheme="tvd")
    print(f"flight: FH {r.fh_m * 1e9:.4f} nm, {r.local_mesh.nodes} unknowns, {r.wall_time_s:.2f} s")
    mesh, cond = r.local_mesh.mesh, case.conditions
    air = cond.air
    velocity = local_flight.velocity_field(cond, mesh)   # the disk's, as the flight's
    out = []
    for scheme in ("tvd", "power_law"):
        st = local_flight.local_setup(case.geometry, cond, mesh, velocity, 15e-9, scheme)
        P = np.ones(st.pattern.n)
        P[:mesh.n] = r.local_mesh.pressure_pa / air.ambient_pa
        _R, J = st.residual_and_jacobian(face_coefficients(st, r.fh_m, r.pitch_rad, r.roll_rad), P)
        out.append(J.tocsc())
    return out


def _gmres(J, b, M):
    count = [0]
    x, info = spla.gmres(J, b, M=M, rtol=RTOL, atol=0.0, restart=50, maxiter=MAX_CYCLES,
                         callback=lambda _r: count.__setitem__(0, count[0] + 1), callback_type="pr_norm")
    ok = info == 0 and np.linalg.norm(J @ x - b) <= 10 * RTOL * np.linalg.norm(b)
    return count[0], ok


def _best(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def candidates(J, Jc):
    """name -> set-up function returning a solve function b -> (iterations, converged)."""
    def direct(kw):
        def setup():
            f = spla.splu(J, **kw)
            return lambda b: (1, bool(np.linalg.norm(J @ f.solve(b) - b) <= RTOL * np.linalg.norm(b)))
        return setup

    def preconditioned(build):
        def setup():
            M = build()
            return lambda b: _gmres(J, b, M)
        return setup

    def compact():
        f = spla.splu(Jc, permc_spec="MMD_AT_PLUS_A", **DIAGONAL_PIVOTS)
        return spla.LinearOperator(J.shape, f.solve)

    out = {"SuperLU MMD(A^T+A)": direct(dict(permc_spec="MMD_AT_PLUS_A", **DIAGONAL_PIVOTS)),
           "SuperLU COLAMD": direct(dict(permc_spec="COLAMD")),
           "GMRES + power-law LU": preconditioned(compact)}
    for group in (_pyamg_candidates, _other_direct_candidates):
        out.update(group(J, preconditioned))
    return out


def _pyamg_candidates(J, preconditioned):
    try:
        import pyamg
    except ImportError:
        print("pyamg not installed: its rows are skipped (pip install pyamg==5.4.1 to measure them)")
        return {}
    Jr = J.tocsr()
    return {"pyamg SA + GMRES": preconditioned(
                lambda: pyamg.smoothed_aggregation_solver(Jr, symmetry="nonsymmetric", max_coarse=500).aspreconditioner()),
            "pyamg AIR + GMRES": preconditioned(lambda: pyamg.air_solver(Jr, max_coarse=500).aspreconditioner())}


def _other_direct_candidates(J, _preconditioned):
    """Sparse direct solvers outside scipy, measured only: ``core/`` is numpy/scipy only
    (DESIGN.md), so none of them can replace SuperLU there."""
    out = {}
    Jr = J.tocsr()
    Jr.sort_indices()

    def checked(solve):
        return lambda b: (1, bool(np.linalg.norm(J @ solve(b) - b) <= RTOL * np.linalg.norm(b)))

    try:
        import pypardiso
    except ImportError:
        print("pypardiso not installed: its row is skipped (pip install pypardiso==0.4.7 mkl==2026.2.2)")
    else:
        def pardiso_solver():
            s = pypardiso.PyPardisoSolver(mtype=11)
            s.set_iparm(8, 0)   # no iterative refinement unless pivots were perturbed
            return s

        def solve_with(s):
            def solve(b):
                s.set_phase(33)
                return s._call_pardiso(Jr, np.asarray(b, float))
            return solve

        def pardiso():   # analysis and factorization: a new pattern's first LU
            s = pardiso_solver()
            s.factorize(Jr)
            return checked(solve_with(s))

        kept = pardiso_solver()
        kept.factorize(Jr)

        def refactor():   # the numeric factorization on the kept analysis
            kept.set_phase(22)
            kept._call_pardiso(Jr, np.zeros(Jr.shape[0]))
            return checked(solve_with(kept))
        out["Pardiso (pypardiso)"] = pardiso
        out["Pardiso refactorization"] = refactor
    try:
        import cvxopt
        import cvxopt.umfpack as umfpack
    except ImportError:
        print("cvxopt not installed: the UMFPACK row is skipped (pip install cvxopt==1.3.3)")
    else:
        coo = J.tocoo()
        A = cvxopt.spmatrix(coo.data.tolist(), coo.row.tolist(), coo.col.tolist(), J.shape)
        symbolic = umfpack.symbolic(A)   # once per pattern (as FillOrdering keeps SuperLU's)

        def umf():
            numeric = umfpack.numeric(A, symbolic)

            def solve(b):
                x = cvxopt.matrix(b)
                umfpack.solve(A, numeric, x)
                return np.array(x).ravel()
            return checked(solve)
        out["UMFPACK numeric (cvxopt)"] = umf
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--slider", default=str(FEMTO), help="design YAML (default the shipped femto)")
    ap.add_argument("--spec", default="257,1,0.02,pressure", help="local mesh n,levels,ratio,criterion")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    J, Jc = final_jacobians(load_case(slider=args.slider), args.spec)
    b = np.random.default_rng(0).standard_normal(J.shape[0])
    print(f"system: {J.shape[0]} unknowns, {J.nnz} nonzeros (power-law pattern {Jc.nnz}); best of {args.repeat}")
    print(f"{'solver':24s} {'set-up s':>9s} {'solve s':>8s} {'iterations':>10s}  converged")
    for name, setup in candidates(J, Jc).items():
        t_setup, solve = _best(setup, args.repeat)
        t_solve, (its, ok) = _best(lambda s=solve: s(b), args.repeat)
        print(f"{name:24s} {t_setup:9.3f} {t_solve:8.4f} {its:10d}  {'yes' if ok else 'NO'}", flush=True)


if __name__ == "__main__":
    main()
