"""Stability maps (``hdd-sim stability``, reference 6.3): the designs' geometry (eq. 5.23), the
instability verdict, the map on the sweep's dask engine with stand-in tasks (store, resume,
retries), bad input, and (slow) a small map of the shipped femto end to end. The modal
stiffness itself is proven in test_modal_stiffness.py."""
import json
import math

import numpy as np
import pytest

from conftest import ROOT
from hdd_sim_ros.core.airbearing.dynamics.modal_id import Mode
from hdd_sim_ros.core.airbearing.dynamics.modal_stiffness import ModalParameters
from hdd_sim_ros.core.airbearing.dynamics.stability import (MIN_RECESS_RATIO, PatternDesign, TapSettings,
                                                            instability_reasons)
from hdd_sim_ros.core.airbearing.dynamics.tap_test import AirBearingMode
from hdd_sim_ros.sweep.stability_map import DesignTask, design_fields, design_key, run_map
from hdd_sim_ros.sweep.store import ResultStore

FEMTO = str(ROOT / "config/sliders/femto_multidepth.yaml")


@pytest.mark.parametrize("ratio", [MIN_RECESS_RATIO, 0.25, 0.5, 0.75, 0.99])
def test_design_diameter_gives_its_recess_ratio(ratio):
    """Eq. 5.23, r = 1 - pi d^2 / (4 p^2), solved for d and back."""
    d = PatternDesign(2e-9, ratio, 25e-9)
    assert d.pattern().recess_ratio == pytest.approx(ratio, abs=1e-12)


@pytest.mark.parametrize("ratio", [0.0, 0.1, 1.0, float("nan")])
def test_design_refuses_a_recess_ratio_circles_cannot_make(ratio):
    with pytest.raises(ValueError, match="recess ratio"):
        PatternDesign(2e-9, ratio, 25e-9)


def _mode(damping_ratio=0.01, k=1e5, c=1e-3):
    return AirBearingMode(Mode(1.8e5, damping_ratio, np.ones(3), 1.0), "pitch", None, ModalParameters(1e-7, k, c))


@pytest.mark.parametrize("mode, what", [(_mode(), None), (_mode(k=-1.0), "negative modal stiffness"),
                                        (_mode(c=-1e-6), "negative modal damping"),
                                        (_mode(damping_ratio=-0.01), "negative damping ratio")],
                         ids=["stable", "stiffness", "damping", "zeta"])
def test_unstable_designs_are_flagged_with_the_reason(mode, what):
    reasons = instability_reasons([_mode(), mode])
    assert (what is None) == (not reasons)
    if what:
        assert len(reasons) == 1 and what in reasons[0] and reasons[0].startswith("mode 2 (pitch)")


def stand_in(task):
    """A design record without a solve: min clearance falls with height and ratio; designs of
    height 3 nm are 'unstable'."""
    h, r = task.design.height_m * 1e9, task.design.recess_ratio
    return {"key": task.key, **design_fields(task.design, task.method), "outcome": "ok",
            "min_clearance_nm": 10.0 - h * r, "modes": [], "unstable": h >= 3, "reasons": ["stand-in"] * (h >= 3),
            "wall_s": 0.01}


CRASHED = set()


def crash_once(task):
    if task.key not in CRASHED:
        CRASHED.add(task.key)
        raise RuntimeError("stand-in worker crash")
    return stand_in(task)



def _tasks(heights=(1.0, 2.0, 3.0), ratios=(0.25, 0.5, 0.75)):
    out = []
    for r in ratios:
        for h in heights:
            d = PatternDesign(h * 1e-9, r, 25e-9)
            out.append(DesignTask(None, d, TapSettings(), "taylor", design_key("h0", d, "taylor")))
    return out


@pytest.mark.slow
def test_map_runs_every_design_in_order_and_a_rerun_runs_nothing(client, tmp_path):
    tasks = _tasks()
    store = ResultStore(tmp_path / "designs.jsonl")
    records, stats = run_map(client, tasks, store, task=stand_in, progress=None)
    assert [r["key"] for r in records] == [t.key for t in tasks]
    assert stats.run == 9 and stats.from_store == 0
    assert [r["min_clearance_nm"] for r in records] == pytest.approx(
        [10.0 - t.design.height_m * 1e9 * t.design.recess_ratio for t in tasks])
    assert sum(r["unstable"] for r in records) == 3
    again, stats = run_map(client, tasks, ResultStore(tmp_path / "designs.jsonl"), task=stand_in, progress=None)
    assert stats.run == 0 and stats.from_store == 9 and again == records


@pytest.mark.slow
def test_a_crashed_design_is_retried_once(client, tmp_path):
    CRASHED.clear()
    records, stats = run_map(client, _tasks(ratios=(0.5,)), ResultStore(tmp_path / "d.jsonl"), task=crash_once,
                             progress=None)
    assert stats.errors == 3 and stats.run == 3 and all(r["outcome"] == "ok" for r in records)


@pytest.mark.parametrize("args, named", [
    (["--pattern-method", "magic"], "--pattern-method"),
    (["--recess-ratio", "1.2"], "--recess-ratio"),
    (["--recess-ratio", "0"], "--recess-ratio"),
    (["--recess-ratio", "0.1"], "--recess-ratio 0.1"),
    (["--pattern-height-nm", "-1"], "--pattern-height-nm"),
    (["--pattern-height-nm"], "--pattern-height-nm"),
    (["--recess-ratio"], "--recess-ratio"),
    pytest.param(["--pattern-height-nm", "1", "40"], "--pattern-height-nm 40: taller than the flying height",
                 marks=pytest.mark.slow),   # a steady flight (~0.5 s)
    (["--pitch-nm", "0"], "--pitch-nm"),
])
def test_bad_input_is_one_line_naming_the_option_exit_2(cli_here, tmp_path, args, named):
    out = tmp_path / "out"
    base = {"--pattern-height-nm": ["1"], "--recess-ratio": ["0.5"]}
    for flag in base:
        if flag in args:
            base[flag] = []
    argv = ["stability", FEMTO, "--grid", "17", "--out", str(out), *args]
    for flag, values in base.items():
        if values:
            argv += [flag, *values]
    run = cli_here(argv)
    assert run.returncode == 2, run.stderr[-2000:]
    lines = [line for line in run.stderr.splitlines() if "error" in line or "hdd-sim stability:" in line]
    assert len(lines) == 1 and named in lines[0], run.stderr
    assert not out.exists()


@pytest.mark.slow
def test_femto_map_end_to_end(tmp_path, run_cli):
    """Two designs on 17 x 17, 30 us, through the ``hdd-sim`` script with a LocalCluster of
    spawned workers (a script without a main guard fails here: each spawned worker re-runs
    it): the smooth design is the plain tap test's numbers (the same solve), the patterned
    one flies lower (Fig. 6.11's trend); JSON and PNG written."""
    from hdd_sim_ros.core.airbearing.dynamics.tap_test import tap_test
    from hdd_sim_ros.core.airbearing.steady.fly import load_case
    run = run_cli(["stability", FEMTO, "--pattern-height-nm", "0", "2", "--recess-ratio", "0.5", "--grid", "17",
                   "--duration-us", "30", "--workers", "2", "--out", str(tmp_path), "--json"], timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout)
    smooth, patterned = out["designs"]
    assert (tmp_path / "stability_map.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "stability.json").read_text())["designs"] == out["designs"]
    assert patterned["min_clearance_nm"] < smooth["min_clearance_nm"]
    case = load_case(FEMTO)
    tap = tap_test(case.geometry, case.conditions, grid=(17, 17), dt_s=1e-7, duration_s=30e-6)
    assert smooth["min_clearance_nm"] == pytest.approx(tap.min_gap_m[0] * 1e9, rel=1e-12)
    assert [m["frequency_khz"] for m in smooth["modes"]] == pytest.approx(
        [m.mode.frequency_hz / 1e3 for m in tap.modes], rel=1e-9)
    assert all(math.isfinite(m["modal_stiffness_n_m"]) for m in smooth["modes"])
