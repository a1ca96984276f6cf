"""A drive part can come from reduced matrices an FE tool exported (.npz / Matrix Market)
instead of its parametric model: exporting the built HAA and reading it back gives the
same assembled model (round trip, to round-off)."""
import numpy as np
import pytest
import scipy.io
import yaml

from hdd_sim_ros.core.structure.drive import apply_overrides, build_drive, build_part, load_drive_config
from hdd_sim_ros.core.structure.drive import ROTATING_PARTS
from test_drive_models import COARSE, DRIVE


@pytest.fixture(scope="module")
def raw():
    return apply_overrides(yaml.safe_load(DRIVE.read_text()), COARSE)


@pytest.fixture(scope="module")
def haa(raw):
    return build_part(load_drive_config(raw), "haa")


def _export_npz(comp, path):
    np.savez(path, M=comp.M.toarray(), K=comp.K.toarray(), C=comp.C.toarray(), r=comp.influence(),
             dof_names=np.array(comp.dof_names), coords=comp.coords)


def _interfaces(comp):
    return {k: [comp.dof_names[i] for i in v] for k, v in comp.interfaces.items()}


def _frequencies(model):
    import scipy.linalg as sl
    w = sl.eigh(model.K.toarray(), model.M.toarray(), eigvals_only=True, subset_by_index=[0, 9])
    return np.sqrt(np.abs(w)) / (2 * np.pi)


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["npz", "matrix_market"])
def test_exported_haa_gives_the_same_model_as_the_parametric_one(tmp_path, raw, haa, fmt):
    if fmt == "npz":
        _export_npz(haa, tmp_path / "haa.npz")
        section = {"exported": str(tmp_path / "haa.npz")}
    else:
        for key in ("M", "K", "C"):
            scipy.io.mmwrite(str(tmp_path / f"{key}.mtx"), getattr(haa, key))
        spec = {"M": "M.mtx", "K": "K.mtx", "C": "C.mtx", "r": haa.influence().tolist(),
                "dof_names": list(haa.dof_names)}
        (tmp_path / "haa.yaml").write_text(yaml.safe_dump(spec))
        np.savetxt(tmp_path / "coords.txt", haa.coords)
        section = {"exported": str(tmp_path / "haa.yaml"), "coords": str(tmp_path / "coords.txt")}
    section["interfaces"] = _interfaces(haa)
    exported_raw = dict(raw, haa=section)
    a = build_drive(load_drive_config(raw), "disk").model
    b = build_drive(load_drive_config(exported_raw), "disk").model
    assert a.dof_names == b.dof_names
    assert np.allclose(_frequencies(a), _frequencies(b), rtol=1e-9)
    assert "haa" in ROTATING_PARTS and haa.rotating


@pytest.mark.slow
def test_exported_part_missing_an_interface_dof_names_it(tmp_path, raw, haa):
    _export_npz(haa, tmp_path / "haa.npz")
    ifaces = _interfaces(haa)
    ifaces["slider"] = ifaces["slider"][:-1] + ["nowhere.uz"]
    cfg = load_drive_config(dict(raw, haa={"exported": str(tmp_path / "haa.npz"), "interfaces": ifaces}))
    with pytest.raises(ValueError, match=r"haa.interfaces.slider: DOF\(s\) nowhere.uz"):
        build_part(cfg, "haa")


@pytest.mark.slow
def test_exported_part_with_a_typo_lists_the_valid_keys(tmp_path, raw, haa):
    _export_npz(haa, tmp_path / "haa.npz")
    cfg = load_drive_config(dict(raw, haa={"exported": str(tmp_path / "haa.npz"), "interface": {}}))
    with pytest.raises(ValueError, match="unknown key.*interface.*valid: exported, coords, interfaces"):
        build_part(cfg, "haa")
