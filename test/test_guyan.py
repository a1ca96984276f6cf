"""Guyan reduction and Shah-Raymund master selection.

Sources
-------
* R. J. Guyan, "Reduction of stiffness and mass matrices", AIAA J. 3 (1965) 380: static
  condensation T = [I; -K_ss^-1 K_sm] is exact for statics (K_r reproduces the static
  flexibility at the masters) and, being a Rayleigh-Ritz projection, gives upper bounds on
  every eigenvalue.
* Accuracy rule used in practice (e.g. Shah and Raymund 1982; R. D. Cook et al., "Concepts and
  Applications of Finite Element Analysis", 4th ed., sec. 11.10): modes well below the lowest
  slave-constrained frequency f_s1 are kept; here: every mode below f_s1 / 4 within 1 %.
* V. N. Shah and M. Raymund, "Analytical selection of masters for the reduced eigenvalue
  problem", Int. J. Numer. Methods Eng. 18 (1982) 89-98: eliminating the largest K_ii/M_ii
  first gives better reduced eigenvalues than an arbitrary choice; compared here with a
  seeded random selection of the same size (and the same required DOFs).
"""
import numpy as np
import pytest
import scipy.linalg as sl

from hdd_sim_ros.core.structure.guyan import guyan_reduce, select_masters, slave_cutoff_hz
from hdd_sim_ros.core.structure.parts_builder import Material, PartBuilder, STEEL, tube_section

PLATE_MAT = Material(200e9, 0.3, 7800.0)


def _freqs_hz(c, count):
    w = sl.eigh(c.K.toarray(), c.M.toarray(), eigvals_only=True, subset_by_index=[0, count - 1])
    return np.sqrt(np.abs(w)) / (2 * np.pi)


def _beam_part():
    """Clamped-free steel shaft, 30 frame elements, with an interface at the tip."""
    b = PartBuilder("beam")
    ids = b.add_nodes([f"n{i}" for i in range(31)], np.c_[np.zeros((31, 2)), np.linspace(0, 0.3, 31)])
    b.add_frames(ids[:-1], ids[1:], STEEL, *tube_section(0.01, 0.006))
    b.fix(ids[0], ("ux", "uy", "uz", "rx", "ry", "rz"))
    return b.build({"tip": [("n30", ("ux", "uy", "uz"))]}, False)


def _plate_part(n=12):
    """Cantilever (CFFF) square steel plate 0.2 m x 2 mm, interface 'corner' at a free corner."""
    b = PartBuilder("plate")
    x = np.linspace(0, 0.2, n + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    ids = b.add_nodes([f"p{i}" for i in range(X.size)], np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)])
    ids = ids.reshape(n + 1, n + 1)
    q = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    b.add_plates(q, 2e-3, PLATE_MAT, membrane=False)
    b.fix(ids[0, :], ("uz", "rx", "ry"))
    return b.build({"corner": [(f"p{ids[-1, -1]}", ("uz",))]}, False)


@pytest.mark.slow
@pytest.mark.parametrize("part,n_masters", [("beam", 24), ("plate", 60)])
def test_guyan_keeps_modes_below_cutoff(part, n_masters):
    """Every full-model mode below f_s1 / 4 is reproduced within 1 % (and from above: the
    reduction is a Rayleigh-Ritz projection) with Shah-Raymund masters."""
    c = _beam_part() if part == "beam" else _plate_part()
    masters = select_masters(c, n_masters)
    r = guyan_reduce(c, masters)
    cutoff = slave_cutoff_hz(c, masters) / 4.0
    full = _freqs_hz(c, min(30, n_masters))
    red = _freqs_hz(r, full.size)
    below = full < cutoff
    assert below.sum() >= 4, "test must cover several modes"
    rel = red[below] / full[below] - 1
    assert np.all(rel > -1e-9) and np.all(rel < 0.01)


def test_guyan_is_exact_for_static_loads():
    """Static tip flexibility of the reduced beam equals the full model's (1e-10 relative):
    condensation is exact in statics (Guyan 1965)."""
    c = _beam_part()
    masters = select_masters(c, 12)
    r = guyan_reduce(c, masters)
    f = np.zeros(c.n)
    tip = c.index("n30.ux")
    f[tip] = 1.0
    u_full = np.linalg.solve(c.K.toarray(), f)[tip]
    fr = np.zeros(r.n)
    fr[r.index("n30.ux")] = 1.0
    u_red = np.linalg.solve(r.K.toarray(), fr)[r.index("n30.ux")]
    assert abs(u_red / u_full - 1) < 1e-10


@pytest.mark.slow
def test_shah_raymund_beats_random_selection():
    """Plate part, 40 masters: the (sequential) Shah-Raymund choice gives a smaller worst relative
    error of the first 8 modes than each of 5 seeded random selections of the same size (rng
    seed 7). (The one-pass ranking is not tested against random: on this plate it clusters the
    masters at the free edge and can lose to a random choice -- which is why the sequential
    criterion is the default.)"""
    method = "sequential"
    c = _plate_part()
    full = _freqs_hz(c, 8)
    req = list(c.interfaces["corner"])

    def worst(masters):
        return np.max(_freqs_hz(guyan_reduce(c, masters), 8) / full - 1)

    err_sr = worst(select_masters(c, 40, method=method))
    rng = np.random.default_rng(7)
    others = np.setdiff1d(np.arange(c.n), req)
    for _ in range(5):
        masters = list(rng.choice(others, 40 - len(req), replace=False)) + req
        assert err_sr < worst(masters)


@pytest.mark.slow
def test_sequential_selection_at_least_as_good_as_one_pass():
    """The recomputing (sequential) criterion keeps the first 8 plate modes at least as well as the
    one-pass ranking (worst relative error, same 40 masters budget)."""
    c = _plate_part()
    full = _freqs_hz(c, 8)
    errs = [np.max(_freqs_hz(guyan_reduce(c, select_masters(c, 40, method=m)), 8) / full - 1)
            for m in ("sequential", "one_pass")]
    assert errs[0] <= errs[1] * 1.0001


def test_reduced_component_keeps_names_coords_interfaces():
    """Reduced DOFs carry the original names and coordinates; interfaces are remapped to them;
    the rotating flag and name survive."""
    c = _plate_part(6)
    masters = select_masters(c, 20)
    r = guyan_reduce(c, masters)
    assert r.name == c.name and r.rotating == c.rotating and r.n == 20
    for i, name in enumerate(r.dof_names):
        assert np.array_equal(r.coords[i], c.coords[c.index(name)])
    assert [r.dof_names[i] for i in r.interfaces["corner"]] == [c.dof_names[i] for i in c.interfaces["corner"]]
    for A in (r.M, r.C, r.K):
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()


def test_missing_interface_or_unknown_master_is_an_error():
    """A master set without an interface DOF names the interface and the DOF; an unknown name
    is rejected; keep=() allows dropping an interface."""
    c = _plate_part(6)
    masters = [m for m in select_masters(c, 20) if m not in [c.dof_names[i] for i in c.interfaces["corner"]]]
    with pytest.raises(ValueError, match="misses interface 'corner' DOF"):
        guyan_reduce(c, masters)
    with pytest.raises(ValueError, match="unknown master DOF 'nope.ux'"):
        guyan_reduce(c, masters + ["nope.ux"])
    r = guyan_reduce(c, masters, keep=())
    assert "corner" not in r.interfaces
    with pytest.raises(ValueError, match="n_masters"):
        select_masters(c, 0)
