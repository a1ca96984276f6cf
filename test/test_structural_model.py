"""StructuralModel validation, loaders, Rayleigh damping, modal analysis and the lumped drive model.

Sources of expected values:
* Rayleigh damping ratio zeta(w) = alpha / (2 w) + beta w / 2 (Chopra, Dynamics of
  Structures, 4th ed., 2012, sec. 11.4); targets 2 % at 10 Hz and 50 kHz
  (dissertation eq. 2.11).
* Fixed-free uniform chain of N equal masses m and springs k:
  w_j = 2 sqrt(k/m) sin((2j - 1) pi / (2 (2N + 1))) (standard lattice result,
  e.g. Meirovitch, Fundamentals of Vibrations, 2001, sec. 8.2).
* Disk umbrella 1043 Hz and HAA first bending 472 Hz: dissertation Table 3.1.
* Centre-clamped free circular plate, axisymmetric mode: lambda^2 = 3.752
  (Leissa, Vibration of Plates, NASA SP-160, 1969, table 2.x).
"""
import dataclasses
import math

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp

from hdd_sim_ros.core.structure.lumped_model import (LUMPED_DOF_NAMES, LumpedDriveParams, build_lumped_model,
                                           component_modal_frequencies_hz, derive_lumped_values,
                                           umbrella_mode)
from hdd_sim_ros.core.structure.structural_model import (MATRIX_MARKET_KEYS, StructuralModel, load_matrix_market,
                                               load_npz, modal_frequencies_hz, rayleigh_coefficients,
                                               rayleigh_damping)


def small_model_arrays(n=3):
    M = np.diag([1.0, 2.0, 3.0][:n]) * 1e-3
    K = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])[:n, :n] * 1e4
    C = 1e-4 * K
    r = np.ones(n)
    names = tuple(f"dof{i}" for i in range(n))
    return M, C, K, r, names


def assert_same_model(a: StructuralModel, b: StructuralModel):
    for name in ("M", "C", "K"):
        assert abs(getattr(a, name) - getattr(b, name)).max() == 0.0, name
    assert np.array_equal(a.r, b.r)
    assert a.dof_names == b.dof_names


# ------------------------------------------------------------ validation
def test_model_converts_to_csr_and_is_frozen():
    M, C, K, r, names = small_model_arrays()
    m = StructuralModel(M, C, K, r, list(names), "x")
    assert all(sp.isspmatrix_csr(getattr(m, k)) for k in ("M", "C", "K"))
    assert m.dof_names == names and m.n == 3 and m.index("dof2") == 2
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.description = "y"
    with pytest.raises(ValueError):
        m.r[0] = 5.0


def test_model_accepts_none_damping_as_zero():
    M, _, K, r, names = small_model_arrays()
    assert StructuralModel(M, None, K, r, names).C.nnz == 0


def _mutations():
    M, C, K, r, names = small_model_arrays()
    asym = K.copy()
    asym[0, 1] *= 1.001
    asym_m = M.copy()
    asym_m[0, 1] = 1e-6
    nanK = K.copy()
    nanK[1, 1] = np.nan
    zeroM = M.copy()
    zeroM[2, 2] = 0.0
    return {
        "asymmetric_K": (dict(K=asym), "K is not symmetric"),
        "asymmetric_M": (dict(M=asym_m), "M is not symmetric"),
        "non_square_M": (dict(M=np.ones((3, 2))), "M must be square"),
        "K_wrong_shape": (dict(K=np.eye(2)), "K has shape"),
        "C_wrong_shape": (dict(C=np.eye(4)), "C has shape"),
        "K_nan": (dict(K=nanK), "K contains NaN"),
        "zero_mass": (dict(M=zeroM), "positive diagonal.*dof2"),
        "r_wrong_length": (dict(r=np.ones(2)), "r has shape"),
        "r_nan": (dict(r=np.array([1.0, np.nan, 1.0])), "r contains NaN"),
        "names_wrong_length": (dict(dof_names=("a", "b")), "dof_names has 2 entries"),
        "names_duplicate": (dict(dof_names=("a", "b", "a")), "unique.*'a'"),
        "names_empty": (dict(dof_names=("a", " ", "c")), r"dof_names\[1\]"),
        "names_single_string": (dict(dof_names="abc"), "single string"),
        "names_not_str": (dict(dof_names=("a", 2, "c")), r"dof_names\[1\]"),
        "description_not_str": (dict(description=3), "description"),
    }


@pytest.mark.parametrize("case", sorted(_mutations()))
def test_invalid_model_is_rejected_naming_the_array(case):
    M, C, K, r, names = small_model_arrays()
    kwargs = dict(M=M, C=C, K=K, r=r, dof_names=names, description="")
    change, msg = _mutations()[case]
    kwargs.update(change)
    with pytest.raises(ValueError, match=msg):
        StructuralModel(**kwargs)


def test_round_off_asymmetry_is_tolerated():
    M, C, K, r, names = small_model_arrays()
    K2 = K.copy()
    K2[0, 1] *= 1 + 1e-12
    StructuralModel(M, C, K2, r, names)


def test_unknown_dof_name_lists_valid_names():
    M, C, K, r, names = small_model_arrays()
    m = StructuralModel(M, C, K, r, names)
    with pytest.raises(ValueError, match=r"unknown DOF name 'slider'.*'dof0', 'dof1', 'dof2'"):
        m.index("slider")


def test_unknown_dof_name_list_is_truncated_for_big_models():
    n = 30
    m = StructuralModel(sp.eye(n), None, sp.eye(n), np.ones(n), [f"n{i}" for i in range(n)])
    with pytest.raises(ValueError, match=r"10 more"):
        m.index("nope")


# ------------------------------------------------------------------- npz
@pytest.mark.parametrize("with_c", [True, False], ids=["with_C", "without_C"])
def test_npz_round_trip_dense(tmp_path, with_c):
    M, C, K, r, names = small_model_arrays()
    arrays = dict(M=M, K=K, r=r, dof_names=np.array(names), description=np.array("demo"))
    if with_c:
        arrays["C"] = C
    np.savez(tmp_path / "m.npz", **arrays)
    loaded = load_npz(tmp_path / "m.npz")
    ref = StructuralModel(M, C if with_c else None, K, r, names, "demo")
    assert_same_model(loaded, ref)
    assert loaded.description == "demo"


def test_npz_round_trip_coordinate_form(tmp_path):
    M, C, K, r, names = small_model_arrays()
    arrays = dict(r=r, dof_names=np.array(names))
    for key, mat in (("M", M), ("K", K), ("C", C)):
        coo = sp.coo_matrix(mat)
        arrays.update({f"{key}_row": coo.row, f"{key}_col": coo.col, f"{key}_val": coo.data})
    np.savez(tmp_path / "c.npz", **arrays)
    loaded = load_npz(str(tmp_path / "c.npz"))
    assert_same_model(loaded, StructuralModel(M, C, K, r, names))
    assert "c.npz" in loaded.description


def _npz_error_cases():
    M, C, K, r, names = small_model_arrays()
    good = dict(M=M, K=K, r=r, dof_names=np.array(names))
    return {
        "missing_M": ({k: v for k, v in good.items() if k != "M"}, r"missing array 'M'.*found arrays: 'K'"),
        "missing_K": ({k: v for k, v in good.items() if k != "K"}, r"missing array 'K'"),
        "missing_r": ({k: v for k, v in good.items() if k != "r"}, r"missing array 'r'.*'M'"),
        "missing_names": ({k: v for k, v in good.items() if k != "dof_names"}, r"missing array 'dof_names'"),
        "M_wrong_shape": (dict(good, M=np.eye(2)), r"M has shape \(2, 2\), expected \(3, 3\)"),
        "r_wrong_shape": (dict(good, r=np.ones(4)), r"r has shape \(4,\)"),
        "names_not_strings": (dict(good, dof_names=np.arange(3)), "dof_names must be a 1-D array of strings"),
        "partial_coordinates": (dict({k: v for k, v in good.items() if k != "M"}, M_row=np.array([0]),
                                     M_col=np.array([0])), "missing M_val"),
        "asymmetric_K": (dict(good, K=K + np.triu(np.ones((3, 3)), 1)), "K is not symmetric"),
    }


@pytest.mark.parametrize("case", sorted(_npz_error_cases()))
def test_npz_loader_errors_name_the_problem(tmp_path, case):
    arrays, msg = _npz_error_cases()[case]
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ValueError, match=msg):
        load_npz(tmp_path / "bad.npz")


def test_npz_missing_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_npz(tmp_path / "nope.npz")


def test_npz_not_an_archive(tmp_path):
    (tmp_path / "text.npz").write_text("not a zip file")
    with pytest.raises(ValueError, match="not a valid .npz"):
        load_npz(tmp_path / "text.npz")


def test_npz_single_array_file(tmp_path):
    np.save(tmp_path / "one.npy", np.eye(2))
    with pytest.raises(ValueError, match="single array"):
        load_npz(tmp_path / "one.npy")


# ------------------------------------------------------- matrix market
def _write_mm_model(tmp_path, r_as="file", names_as="file", with_c=True):
    M, C, K, r, names = small_model_arrays()
    scipy.io.mmwrite(str(tmp_path / "M.mtx"), sp.coo_matrix(M))
    scipy.io.mmwrite(str(tmp_path / "K.mtx"), sp.coo_matrix(K))
    spec = {"M": "M.mtx", "K": "K.mtx", "description": "mm demo"}
    if with_c:
        scipy.io.mmwrite(str(tmp_path / "C.mtx"), sp.coo_matrix(C))
        spec["C"] = "C.mtx"
    if r_as == "file":
        scipy.io.mmwrite(str(tmp_path / "r.mtx"), r.reshape(-1, 1))
        spec["r"] = "r.mtx"
    else:
        spec["r"] = r.tolist()
    if names_as == "file":
        (tmp_path / "dofs.txt").write_text("# DOF names\n" + "\n".join(names) + "\n\n")
        spec["dof_names"] = "dofs.txt"
    else:
        spec["dof_names"] = list(names)
    return spec, StructuralModel(M, C if with_c else None, K, r, names, "mm demo")


@pytest.mark.parametrize("r_as,names_as,with_c", [("file", "file", True), ("list", "list", False),
                                                  ("list", "file", True)],
                         ids=["files", "inline_lists_no_C", "mixed"])
def test_matrix_market_round_trip(tmp_path, r_as, names_as, with_c):
    spec, ref = _write_mm_model(tmp_path, r_as, names_as, with_c)
    loaded = load_matrix_market(spec, tmp_path)
    assert_same_model(loaded, ref)
    assert loaded.description == "mm demo"


def test_matrix_market_unknown_key_lists_valid_keys(tmp_path):
    spec, _ = _write_mm_model(tmp_path)
    spec["damping"] = "C.mtx"
    with pytest.raises(ValueError, match=r"unknown key\(s\) 'damping'.*valid keys: 'M', 'K', 'C'"):
        load_matrix_market(spec, tmp_path)
    assert "dof_names" in MATRIX_MARKET_KEYS


@pytest.mark.parametrize(
    "change,msg",
    [(dict(M=None), "missing required key 'M'"),
     (dict(M="nope.mtx"), r"spec\['M'\]: file .*nope.mtx.* does not exist"),
     (dict(K="garbage.mtx"), r"spec\['K'\]: .* not a readable Matrix Market"),
     (dict(r=[1.0, 1.0]), r"spec\['r'\] has 2 entries, expected 3"),
     (dict(r=["a", 1, 2]), "numbers only"),
     (dict(dof_names=["a", "b"]), r"spec\['M'\]: matrix has shape \(3, 3\), expected \(2, 2\)"),
     (dict(M=3), "must be a file name"),
     (dict(description=5), "description")],
    ids=["missing_M", "missing_file", "bad_file", "r_short", "r_not_numbers", "names_short", "M_not_str",
         "description_not_str"],
)
def test_matrix_market_errors_name_the_key(tmp_path, change, msg):
    spec, _ = _write_mm_model(tmp_path)
    (tmp_path / "garbage.mtx").write_text("hello\n")
    for k, v in change.items():
        if v is None:
            spec.pop(k)
        else:
            spec[k] = v
    with pytest.raises(ValueError, match=msg):
        load_matrix_market(spec, tmp_path)


def test_matrix_market_spec_must_be_a_mapping(tmp_path):
    with pytest.raises(ValueError, match="mapping"):
        load_matrix_market(["M.mtx"], tmp_path)


# ------------------------------------------------------ rayleigh / modal
@pytest.mark.parametrize("zeta1,f1,zeta2,f2", [(0.02, 10.0, 0.02, 50e3), (0.01, 100.0, 0.05, 5e3)],
                         ids=["eq_2_11_2pct_10Hz_50kHz", "unequal"])
def test_rayleigh_damping_hits_both_target_ratios(zeta1, f1, zeta2, f2):
    # a 2-DOF model whose modes sit exactly at f1 and f2: modal ratio phi^T C phi / (2 w phi^T M phi)
    w = 2 * np.pi * np.array([f1, f2])
    Phi = np.array([[1.0, 1.0], [1.0, -2.0]])
    Minv_modal = np.diag([1.0, 2.0])
    M = np.linalg.inv(Phi.T) @ Minv_modal @ np.linalg.inv(Phi)
    K = np.linalg.inv(Phi.T) @ (Minv_modal @ np.diag(w ** 2)) @ np.linalg.inv(Phi)
    C = rayleigh_damping(M, K, zeta1, f1, zeta2, f2)
    for j, target in enumerate((zeta1, zeta2)):
        phi = Phi[:, j]
        zeta = phi @ C @ phi / (2 * w[j] * (phi @ M @ phi))
        assert zeta == pytest.approx(target, rel=1e-10)
    alpha, beta = rayleigh_coefficients(zeta1, f1, zeta2, f2)
    assert np.allclose(C, alpha * M + beta * K, rtol=1e-14, atol=0)
    assert sp.issparse(rayleigh_damping(sp.csr_matrix(M), sp.csr_matrix(K), zeta1, f1, zeta2, f2))


@pytest.mark.parametrize("args,msg", [((-0.1, 10, 0.02, 5e4), "zeta1"), ((0.02, 0, 0.02, 5e4), "f1_hz"),
                                      ((0.02, 10, 0.02, 10), "differ")],
                         ids=["negative_zeta", "zero_freq", "same_freq"])
def test_rayleigh_damping_rejects_bad_targets(args, msg):
    with pytest.raises(ValueError, match=msg):
        rayleigh_damping(np.eye(2), np.eye(2), *args)


@pytest.mark.parametrize("n", [5, 600], ids=["dense_eigh", "sparse_shift_invert"])
def test_modal_frequencies_match_fixed_free_chain(n):
    m, k = 1e-3, 1e5
    main = np.full(n, 2 * k)
    main[-1] = k
    K = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr")
    model = StructuralModel(sp.eye(n, format="csr") * m, None, K, np.ones(n), [f"x{i}" for i in range(n)])
    f = modal_frequencies_hz(model, 4)
    j = np.arange(1, 5)
    exact = 2 * np.sqrt(k / m) * np.sin((2 * j - 1) * np.pi / (2 * (2 * n + 1))) / (2 * np.pi)
    assert np.allclose(f, exact, rtol=1e-9)


def test_modal_frequencies_count_is_validated():
    M, C, K, r, names = small_model_arrays()
    with pytest.raises(ValueError, match="count"):
        modal_frequencies_hz(StructuralModel(M, C, K, r, names), 4)


# ----------------------------------------------------------- lumped model
def test_lumped_model_builds_with_documented_dofs():
    model = build_lumped_model()
    assert model.dof_names == LUMPED_DOF_NAMES == ("disk_at_slider", "disk_at_ramp", "arm_tip", "slider")
    assert np.array_equal(model.r, np.ones(4))
    assert "1043 Hz" in model.description


def test_lumped_component_frequencies_hit_table_3_1():
    f = component_modal_frequencies_hz()
    print("component modes (Hz):", f)
    assert f["disk_umbrella"] == pytest.approx(1043.0, rel=1e-9)     # Table 3.1 disk (0,0)
    assert f["haa_first_bending"] == pytest.approx(472.0, rel=1e-9)  # Table 3.1 HAA 1st bending


def test_lumped_assembled_frequencies_lie_in_documented_bands():
    f = modal_frequencies_hz(build_lumped_model(), 4)
    print("assembled modes (Hz):", f)
    # bands documented in hdd_sim_ros.core.structure.lumped_model ("Resulting frequencies")
    assert abs(f[0] / 1043.0 - 1.0) <= 0.01
    assert 2e3 <= f[2] <= 4e3
    assert 100e3 <= f[3] <= 200e3


def test_lumped_disk_reproduces_plate_umbrella_mode():
    # the two-mass chain carries the plate's modal mass and shock participation (module docstring)
    d = derive_lumped_values()
    phi = d.umbrella.shape_at_slider
    assert d.m_disk_at_slider * phi ** 2 + d.m_disk_at_ramp == pytest.approx(d.umbrella.modal_mass_kg, rel=1e-12)
    assert d.m_disk_at_slider * phi + d.m_disk_at_ramp == pytest.approx(d.umbrella.participation_kg, rel=1e-12)
    # plate mass of a 65 mm / 20 mm, 0.635 mm glass disk: rho h pi (ro^2 - ri^2)
    assert d.umbrella.disk_mass_kg == pytest.approx(2540 * 0.635e-3 * math.pi * (32.5e-3 ** 2 - 10e-3 ** 2))
    # plate theory lands within 5 % of Table 3.1 (documented)
    assert abs(d.umbrella.plate_frequency_hz / 1043.0 - 1.0) < 0.05


def test_ritz_umbrella_mode_recovers_centre_clamped_plate():
    # Leissa (1969): clamped at the centre, free edge, axisymmetric: lambda^2 = w a^2 sqrt(rho h / D) = 3.752
    p = LumpedDriveParams(disk_clamp_radius_m=1e-7, slider_radius_m=20e-3, disk_poisson_ratio=0.3)
    um = umbrella_mode(p)
    D = p.disk_youngs_modulus_pa * p.disk_thickness_m ** 3 / (12 * (1 - 0.3 ** 2))
    lam2 = 2 * math.pi * um.plate_frequency_hz * p.disk_outer_radius_m ** 2 * math.sqrt(
        p.disk_density_kg_m3 * p.disk_thickness_m / D)
    assert lam2 == pytest.approx(3.752, abs=0.005)


def test_lumped_model_has_rayleigh_damping_of_eq_2_11():
    model = build_lumped_model()
    alpha, beta = rayleigh_coefficients(0.02, 10.0, 0.02, 50e3)
    assert abs(model.C - (alpha * model.M + beta * model.K)).max() <= 1e-12 * abs(model.C).max()


@pytest.mark.parametrize(
    "field,value",
    [("arm_tip_mass_kg", -1e-6), ("air_bearing_stiffness_n_m", -1.0), ("disk_thickness_m", -1.0),
     ("disk_density_kg_m3", float("nan")), ("haa_first_bending_hz", 0.0), ("damping_ratio_1", -0.01),
     ("disk_poisson_ratio", 0.6), ("gimbal_stiffness_n_m", "stiff")],
)
def test_lumped_params_reject_non_physical_values_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        LumpedDriveParams(**{field: value})


def test_lumped_film_spring_may_be_zero_when_the_film_is_coupled_from_outside():
    """air_bearing_stiffness_n_m = 0: no film spring (the coupled op-shock's film replaces it).
    The slider then hangs on the gimbal alone, and the HAA's first bending is the unloaded
    component's 472 Hz of the reference's Table 3.1 (by construction of k_arm), the disk's
    umbrella mode its 1043 Hz."""
    from hdd_sim_ros.core.structure.structural_model import modal_frequencies_hz
    f = modal_frequencies_hz(build_lumped_model(LumpedDriveParams(air_bearing_stiffness_n_m=0.0)), 2)
    assert f[0] == pytest.approx(472.0, rel=1e-6) and f[1] == pytest.approx(1043.0, rel=1e-3)


def test_lumped_params_reject_slider_outside_disk():
    with pytest.raises(ValueError, match="slider_radius_m"):
        LumpedDriveParams(slider_radius_m=40e-3)


def test_lumped_params_reject_gimbal_too_soft_for_haa_mode():
    with pytest.raises(ValueError, match="gimbal_stiffness_n_m"):
        derive_lumped_values(LumpedDriveParams(gimbal_stiffness_n_m=1.0))
