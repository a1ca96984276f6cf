"""``hdd-sim modes`` and the default drive against Table 3.1 of the reference.

Sources: Table 3.1 (HAA 472 / 1631 / 2489 Hz; disk (0,0) 1043, (0,1) 1210/850,
(0,2) 1604/885 Hz forward/backward; base plate 1313 / 2243 / 2595 Hz); the split of a
spinning disk's n-diameter pair seen in the stationary frame, f_fwd - f_bwd = 2 n f_rot
(e.g. Lamb and Southwell 1921; reference eq. 2.1): (1210 - 850) / 2 = 180 Hz and
(1604 - 885) / 4 = 179.75 Hz, i.e. 10 800 rpm.
"""
import json

import pytest

from hdd_sim_ros.cli.modes import run_modes
from test_drive_models import DRIVE

TABLE_3_1_SPLIT = {1: (1210.0, 850.0), 2: (1604.0, 885.0)}


@pytest.fixture(scope="module")
def disk_modes_result():
    return run_modes(DRIVE, "disk", count=12)


@pytest.mark.slow
def test_disk_speed_from_the_table_split_is_the_default_rpm(disk_modes_result):
    """rpm = 60 (f_fwd - f_bwd) / (2 n) from Table 3.1 for n = 1 and 2, within 0.5 % (the tuned 10 764 rpm includes centrifugal stiffening)."""
    for n, (fwd, bwd) in TABLE_3_1_SPLIT.items():
        assert disk_modes_result["disk"]["rpm"] == pytest.approx(60 * (fwd - bwd) / (2 * n), rel=5e-3)


@pytest.mark.slow
def test_forward_backward_split_of_the_model_is_2_n_f_rot(disk_modes_result):
    """Model I disk pairs (0,n): f_fwd - f_bwd = 2 n f_rot within 3 % (the FE gyroscopic term)."""
    f_rot = disk_modes_result["disk"]["rpm"] / 60
    modes = [m for m in disk_modes_result["modes"] if m["component"] == "disk"]
    for n in (1, 2):
        fwd = [m["freq_hz"] for m in modes if m["nodal_diameters"] == n and m["nodal_circles"] == 0
               and m["direction"] == "forward"]
        bwd = [m["freq_hz"] for m in modes if m["nodal_diameters"] == n and m["nodal_circles"] == 0
               and m["direction"] == "backward"]
        assert fwd and bwd
        assert fwd[0] - bwd[0] == pytest.approx(2 * n * f_rot, rel=0.03)


@pytest.mark.slow
def test_modes_json_has_the_documented_fields(run_cli):
    proc = run_cli(["modes", DRIVE, "--model", "disk", "--json", "--count", "5"])
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert len(out["modes"]) == 5
    assert set(out["modes"][0]) == {"freq_hz", "component", "label", "nodal_diameters", "nodal_circles", "direction"}
    assert set(out["disk"]) == {"outer_radius_m", "clamp_radius_m", "thickness_m", "youngs_modulus_pa",
                                "density_kg_m3", "poisson", "rpm"}


def test_modes_with_unknown_model_exits_2_listing_the_models(cli_here):
    proc = cli_here(["modes", DRIVE, "--model", "nope"])
    assert proc.returncode == 2
    assert "valid models: disk, disk_support, actuator, full" in proc.stderr


TABLE_3_1_DISK = {(0, "standing"): 1043.0, (1, "forward"): 1210.0, (1, "backward"): 850.0,
                  (2, "forward"): 1604.0, (2, "backward"): 885.0}


@pytest.mark.slow
@pytest.mark.parametrize("key", list(TABLE_3_1_DISK), ids=lambda k: f"n{k[0]}-{k[1]}")
def test_default_drive_disk_matches_table_3_1(key):
    """The default drive's disk (clamped at its inner radius, as in Table 3.1's disk column)
    at its speed: the (0, n) modes within 5 % of Table 3.1."""
    import yaml

    from hdd_sim_ros.core.structure.disk import build_disk, clamped
    from hdd_sim_ros.core.structure.disk_modes import disk_modes
    from hdd_sim_ros.core.structure.drive import load_drive_config
    cfg = load_drive_config(yaml.safe_load(DRIVE.read_text()))
    modes = disk_modes(clamped(build_disk(cfg.disk)), n_modes=14)
    n, direction = key
    found = [m.freq_hz for m in modes if m.nodal_circles == 0 and m.nodal_diameters == n and m.direction == direction]
    assert found, [(m.nodal_diameters, m.nodal_circles, m.direction) for m in modes]
    assert found[0] == pytest.approx(TABLE_3_1_DISK[key], rel=0.05)
