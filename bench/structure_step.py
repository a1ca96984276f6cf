"""Time per Newmark step of the ``full`` drive model and time of its first 30 modes.

    .venv/bin/python bench/structure_step.py [--steps N] [--repeats R] [--profile]

Step variants (``A a = X``, ``A = M + gamma dt C(t) + beta dt^2 K(t)``), each timed
``R`` times over ``N`` steps, interleaved so that load from other processes hits all
of them alike; the median of the R runs is printed:

  constant bearings (no time-varying blocks):
    newmark    NewmarkSolver: A0 factored once (LUFactor: SuperLU, symmetric
               MMD_AT_PLUS_A order on the diagonally scaled A0);
  seeking actuator (ball bearings time-varying, ``ball_bearings.seek_rate_rad_s``):
    woodbury   NewmarkSolver(varying_method="woodbury"): A0 factored once, the bearing
               blocks by the Woodbury identity;
    block      NewmarkSolver(varying_method="block"): block factorization of eq. 2.58,
               A11 factored once, the (m, m) Schur complement S(t) per step;
    lu_each    sparse LU of the whole A(t) at every step (baseline of section 2.4.2).

Kernel timings of the constant-factor solve ``A0^-1 x`` (the dominant per-step cost)
compare the LUFactor ordering with SuperLU's default (COLAMD, partial pivoting) and
dense LAPACK getrs, which is what picks the sparse/dense choice in LUFactor.
``--profile`` adds a cProfile of each NewmarkSolver variant (top functions by own time).
Targets (issue): <= 1 ms per step on both, <= 10 s for 30 modes.
"""
import argparse
import cProfile
import io
import os
import pstats
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.integrate.block_factor import LUFactor  # noqa: E402
from hdd_sim_ros.core.integrate.newmark import NewmarkParams, NewmarkSolver, State  # noqa: E402
from hdd_sim_ros.core.structure.drive import apply_overrides, build_drive, load_drive_config  # noqa: E402
from hdd_sim_ros.core.structure.modes import drive_modes  # noqa: E402

DT_NS, BETA, GAMMA = 10_000, 0.25, 0.5
SHOCK_M_S2 = 400 * 9.81


class _NewmarkRun:
    """Steps a NewmarkSolver from rest under a constant shock load."""

    def __init__(self, model, varying, method):
        self.solver = NewmarkSolver(model.M, model.C, model.K, NewmarkParams(BETA, GAMMA),
                                    varying=varying, varying_method=method)
        self.F = -(model.M @ model.r) * SHOCK_M_S2
        n = model.n
        self.state = self.solver.step(self.solver.initial_state(np.zeros(n), np.zeros(n), np.zeros(n)),
                                      DT_NS, self.F)

    def run(self, steps):
        state, F, step = self.state, self.F, self.solver.step
        for _ in range(steps):
            state = step(state, DT_NS, F)
        self.state = state


class _LUEachRun:
    """The same steps with a fresh sparse LU of the whole A(t) every step."""

    def __init__(self, model, varying):
        self.M, self.C, self.K = (sp.csr_matrix(x) for x in (model.M, model.C, model.K))
        self.blocks = varying
        self.vd = np.unique(np.concatenate([b.dofs for b in varying]))
        self.F = -(model.M @ model.r) * SHOCK_M_S2
        n = model.n
        self.u, self.v, self.a, self.t_ns = np.zeros(n), np.zeros(n), np.zeros(n), 0
        Ct, Kt = self._matrices(0.0)
        self.a = spla.splu(sp.csc_matrix(self.M)).solve(self.F - Ct @ self.v - Kt @ self.u)

    def _matrices(self, t_s):
        n, vd = self.M.shape[0], self.vd
        cv, kv = np.zeros((vd.size, vd.size)), np.zeros((vd.size, vd.size))
        for b in self.blocks:
            c, k = b.evaluate(t_s)
            pos = np.searchsorted(vd, b.dofs)
            cv[np.ix_(pos, pos)] += c
            kv[np.ix_(pos, pos)] += k
        rows, cols = np.repeat(vd, vd.size), np.tile(vd, vd.size)
        return (self.C + sp.csr_matrix((cv.ravel(), (rows, cols)), shape=(n, n)),
                self.K + sp.csr_matrix((kv.ravel(), (rows, cols)), shape=(n, n)))

    def run(self, steps):
        dt = DT_NS * 1e-9
        for _ in range(steps):
            self.t_ns += DT_NS
            Ct, Kt = self._matrices(self.t_ns * 1e-9)
            u_t = self.u + dt * self.v + (0.5 - BETA) * dt * dt * self.a
            v_t = self.v + (1.0 - GAMMA) * dt * self.a
            A = sp.csc_matrix(self.M + GAMMA * dt * Ct + BETA * dt * dt * Kt)
            self.a = spla.splu(A).solve(self.F - Ct @ v_t - Kt @ u_t)
            self.u, self.v = u_t + BETA * dt * dt * self.a, v_t + GAMMA * dt * self.a

    @property
    def state(self):
        return State(self.t_ns, self.u, self.v, self.a)


def _median_ms(variants, steps, repeats):
    """Interleaved timing: {label: median ms per step over ``repeats`` runs of ``steps`` steps}."""
    times = {label: [] for label in variants}
    for _ in range(repeats):
        for label, (runner, k) in variants.items():
            t = time.perf_counter()
            runner.run(k)
            times[label].append(1e3 * (time.perf_counter() - t) / k)
    return {label: float(np.median(v)) for label, v in times.items()}


def _kernel_us(fn, calls, repeats):
    runs = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(calls):
            fn()
        runs.append(1e6 * (time.perf_counter() - t) / calls)
    return float(np.median(runs))


def _profile(label, runner, steps, top=10):
    prof = cProfile.Profile()
    prof.enable()
    runner.run(steps)
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    lines = [ln for ln in out.getvalue().splitlines() if ln.strip()]
    start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
    print(f"profile of {steps} steps, {label} (own time, s):")
    for ln in lines[start:start + top + 1]:
        print("   " + ln.replace(str(ROOT) + "/", "").replace(sys.prefix + "/", ""))


def _rel(x, ref):
    return float(np.linalg.norm(x - ref) / np.linalg.norm(ref))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--profile", action="store_true", help="also print a cProfile of each variant")
    args = ap.parse_args(argv)
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    raw = yaml.safe_load((ROOT / "config" / "drives" / "drive_2p5in.yaml").read_text())
    t0 = time.perf_counter()
    static = build_drive(load_drive_config(raw), "full")
    seeking = build_drive(load_drive_config(apply_overrides(raw, ["ball_bearings.seek_rate_rad_s=5.0"])), "full")
    vd = np.unique(np.concatenate([b.dofs for b in seeking.system.varying]))
    print(f"build full model: {time.perf_counter() - t0:.2f} s, n = {static.model.n} DOFs; seeking: "
          f"{len(seeking.system.varying)} time-varying blocks on m = {vd.size} DOFs")

    # 1. constant-factor kernels: A0^-1 x
    m = static.model
    dt = DT_NS * 1e-9
    A0 = sp.csc_matrix(m.M + GAMMA * dt * m.C + BETA * dt * dt * m.K)
    x = np.random.default_rng(0).normal(size=m.n)
    kernels = {
        "LUFactor (scaled, MMD_AT_PLUS_A sym)": LUFactor(A0, "A0", dense=False),
        "splu default (COLAMD, pivoting)": spla.splu(A0),
        "dense LAPACK getrs": LUFactor(A0, "A0", dense=True),
    }
    print(f"constant-factor solve A0^-1 x (median of {args.repeats}):")
    for label, lu in kernels.items():
        fill = lu.fill if isinstance(lu, LUFactor) else lu.L.nnz + lu.U.nnz
        us = _kernel_us(lambda lu=lu: lu.solve(x), 10 * args.steps // 3 or 1, args.repeats)
        print(f"  {label:38s} {us:7.1f} us  (factor entries {fill})")

    # 2. full steps, interleaved
    const = {"newmark": (_NewmarkRun(static.model, (), "auto"), args.steps)}
    seek = {
        "woodbury": (_NewmarkRun(seeking.model, seeking.system.varying, "woodbury"), args.steps),
        "block": (_NewmarkRun(seeking.model, seeking.system.varying, "block"), args.steps),
        "lu_each": (_LUEachRun(seeking.model, seeking.system.varying), max(5, args.steps // 20)),
    }
    for label, variants in (("constant bearings", const), ("seeking actuator", seek)):
        res = _median_ms(variants, args.steps, args.repeats)
        for name, ms in res.items():
            print(f"  {name:9s}({label}): {ms:.3f} ms/step")
    auto = NewmarkSolver(seeking.model.M, seeking.model.C, seeking.model.K,
                         varying=seeking.system.varying).varying_method
    print(f"  varying_method='auto' resolves to {auto!r}")

    # 3. exactness: both methods from the same start over the same number of steps
    k = args.steps * args.repeats + 1
    wb, bl = seek["woodbury"][0].state, seek["block"][0].state
    print(f"  block vs woodbury after {k} steps: u {_rel(bl.u, wb.u):.1e}, v {_rel(bl.v, wb.v):.1e} relative")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.profile:
        _profile("constant bearings, newmark", const["newmark"][0], args.steps)
        for name in ("woodbury", "block"):
            _profile(f"seeking actuator, {name}", seek[name][0], args.steps)
    t = time.perf_counter()
    modes = drive_modes(static.system, 30)
    print(f"modal analysis, first 30 modes: {time.perf_counter() - t:.2f} s "
          f"({modes[0].freq_hz:.0f} .. {modes[-1].freq_hz:.0f} Hz)")


if __name__ == "__main__":
    main()
