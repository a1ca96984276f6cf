"""drive config ``air_bearing.slider``: the linear air-bearing stand-in takes its stiffness and
preload from flying a slider design (hdd_sim_ros.core.coupled.slider_stand_in.resolve_air_bearing; validating the drive
flies nothing)
instead of numbers copied by hand. Expected values: the steady solver's own result for the
same design (fly_case), exactly; errors name the field."""
import copy
import functools

import numpy as np
import pytest
import yaml

from conftest import ROOT
from hdd_sim_ros.participants import drive_outputs
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case
from hdd_sim_ros.core.coupled.slider_stand_in import resolve_air_bearing
from hdd_sim_ros.core.structure.drive import load_drive_config

SLIDER = "config/sliders/femto_multidepth_tfc.yaml"   # its own 193 x 193 settings: ~2.5 s to fly


@functools.lru_cache(maxsize=1)
def _expected_stiffness():
    return fly_case(load_case(slider=str(ROOT / SLIDER))).stiffness


@pytest.fixture(scope="module")
def raw():
    return yaml.safe_load((ROOT / drive_outputs.DEFAULT_DRIVE).read_text())


def _with_air_bearing(raw, section):
    out = copy.deepcopy(raw)
    out["air_bearing"] = section
    return out


@pytest.mark.slow
def test_slider_gives_the_solver_stiffness_and_the_design_preload(raw, monkeypatch):
    monkeypatch.chdir(ROOT)
    cfg = resolve_air_bearing(load_drive_config(_with_air_bearing(raw, {"slider": SLIDER})))
    case = load_case(slider=SLIDER)
    expect = _expected_stiffness()
    np.testing.assert_array_equal(np.array(cfg.air_bearing.stiffness), expect)
    assert cfg.air_bearing.preload_n == case.conditions.preload_n
    assert cfg.air_bearing.slider == SLIDER
    # the resolved numbers are part of the config the drive cache is keyed on
    assert cfg.raw["air_bearing"]["stiffness"] == np.asarray(expect).tolist()


def test_disabled_section_does_not_fly_the_design(raw):
    cfg = load_drive_config(_with_air_bearing(raw, {"slider": "/nonexistent.yaml", "enabled": False}))
    assert cfg.air_bearing is None


@pytest.mark.slow
def test_slider_replaces_numbers_already_in_the_section(raw, monkeypatch):
    """The default drive file has numbers; ``--set drive.air_bearing.slider=...`` must win."""
    monkeypatch.chdir(ROOT)
    section = {**raw["air_bearing"], "enabled": True, "slider": SLIDER}
    cfg = resolve_air_bearing(load_drive_config(_with_air_bearing(raw, section)))
    np.testing.assert_array_equal(np.array(cfg.air_bearing.stiffness), _expected_stiffness())


@pytest.mark.parametrize("section, message", [
    ({"slider": "/nonexistent/slider.yaml"}, "air_bearing.slider"),
    ({"enabled": True, "preload_n": 0.01}, "stiffness: required"),
])
def test_bad_slider_section_names_the_field(raw, section, message, monkeypatch):
    monkeypatch.chdir(ROOT)
    with pytest.raises(ValueError, match=message):
        resolve_air_bearing(load_drive_config(_with_air_bearing(raw, section)))
