"""``hdd-sim steady`` and the air_bearing_solver node: same attitude from the CLI, the
single-process run and the separate-process run; JSON keys of issue #3; CML import flies."""
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, cli_env
from hdd_sim_ros.bag.reader import read_messages

FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"
STEADY_SCENARIO = ROOT / "config" / "scenarios" / "steady_femto.yaml"
COARSE = ["solver.nx=49", "solver.ny=49"]
JSON_KEYS = {"fh_nm", "pitch_urad", "roll_urad", "min_fh_nm", "min_fh_xy_mm", "load_gf", "positive_force_gf",
             "negative_force_gf", "stiffness", "grid", "iterations", "wall_time_s"}


def _steady(*args):
    proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "steady", *map(str, args)], cwd=ROOT,
                          env=cli_env(), capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    return proc


@pytest.fixture(scope="module")
def cli_result():
    proc = _steady(FEMTO, *[a for kv in COARSE for a in ("--set", kv)], "--json")
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.splitlines()[-1])


@pytest.mark.slow
def test_steady_json_has_the_promised_keys(cli_result):
    assert JSON_KEYS <= set(cli_result)
    assert cli_result["grid"] == {"nx": 49, "ny": 49}
    assert np.shape(cli_result["stiffness"]) == (3, 3)
    # the femto design's preload (config/sliders/femto_multidepth.yaml: 1.5 gf) is balanced
    assert cli_result["load_gf"] == pytest.approx(1.5, rel=1e-3)
    assert cli_result["positive_force_gf"] + cli_result["negative_force_gf"] == pytest.approx(1.5, rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("layout", ["single", "processes"])
def test_node_records_the_same_attitude_as_the_cli(tmp_path, cli_result, layout):
    sets = [a for kv in COARSE for a in ("--set", f"air_bearing_solver.set.{kv}")]
    proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", STEADY_SCENARIO, "--layout", layout,
                           "--bag", tmp_path / "run", "--json", *sets], cwd=ROOT, env=cli_env(), capture_output=True,
                          text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = {}
    for topic, _, _, msg in read_messages(tmp_path / "run" / "bag"):
        if topic.endswith("air_bearing/attitude"):
            got["attitude"] = dict(zip(msg.name, msg.position))
        elif topic.endswith("air_bearing/pressure"):
            got["pressure"] = np.frombuffer(bytes(msg.data), dtype="<f4").reshape(msg.height, msg.width)
            assert msg.encoding == "32FC1"
    att = got["attitude"]
    # identical numbers whatever the process layout (same solver, same inputs)
    assert att["fh"] * 1e9 == pytest.approx(cli_result["fh_nm"], rel=1e-12)
    assert att["pitch"] * 1e6 == pytest.approx(cli_result["pitch_urad"], rel=1e-12)
    assert att["roll"] * 1e6 == pytest.approx(cli_result["roll_urad"], rel=1e-12, abs=1e-9)
    assert got["pressure"].shape == (49, 49)
    assert got["pressure"].max() > 101325.0  # super-ambient pads (absolute pressure, Pa)


@pytest.mark.slow
def test_a_local_mesh_flight_records_its_mesh_beside_the_pressure_map(tmp_path):
    """On the local mesh (the accurate default; coarse here: 129-equivalent, one level) the
    node records air_bearing/mesh, the refinement level under every pixel of the pressure
    map (mono8, same grid and frame), with both levels present and the refined cells where
    the pressure map's cells are smallest."""
    local = ["solver.grid=local", "solver.nx=129", "solver.ny=129", "solver.levels=1", "solver.ratio=0.2"]
    sets = [a for kv in local for a in ("--set", f"air_bearing_solver.set.{kv}")]
    proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", STEADY_SCENARIO, "--layout", "single",
                           "--bag", tmp_path / "run", "--json", *sets], cwd=ROOT, env=cli_env(), capture_output=True,
                          text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-3000:]
    maps = {}
    for topic, _, _, msg in read_messages(tmp_path / "run" / "bag"):
        for name, dtype in (("pressure", "<f4"), ("mesh", np.uint8)):
            if topic.endswith(f"air_bearing/{name}"):
                maps[name] = (msg, np.frombuffer(bytes(msg.data), dtype=dtype).reshape(msg.height, msg.width))
    (pmsg, pressure), (mmsg, levels) = maps["pressure"], maps["mesh"]
    assert mmsg.encoding == "mono8" and mmsg.step == mmsg.width
    assert levels.shape == pressure.shape == (129, 129) and mmsg.header.frame_id == pmsg.header.frame_id
    assert set(np.unique(levels)) == {0, 1}
    # a level-0 cell spans 2 x 2 pixels (from an even one) of one pressure value (inside the
    # ambient border row and column); a level-1 cell one pixel
    corner = pressure[2:-1:2, 2:-1:2]
    coarse = levels[2:-1:2, 2:-1:2] == 0
    assert 0 < coarse.sum() < coarse.size
    for di, dj in ((0, 1), (1, 0), (1, 1)):
        other = pressure[2 + di:pressure.shape[0] - 1 + di:2, 2 + dj:pressure.shape[1] - 1 + dj:2]
        assert np.array_equal(corner[coarse], other[coarse])
        assert not np.array_equal(corner[~coarse], other[~coarse])


@pytest.mark.slow
def test_cml_tfc3_imports_and_flies(capsys):
    """The real CML design config/cml_cases/tfc3 (from shared/reference/cml_cases) flies (the
    coarse preset here: 65 x 65 uniform, power-law flux)."""
    proc = _steady("--cml", ROOT / "config" / "cml_cases" / "tfc3", "--set", "solver.preset=coarse", "--json")
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.splitlines()[-1])
    with capsys.disabled():
        print(f"\ntfc3 (65 x 65): FH {out['fh_nm']:.2f} nm, pitch {out['pitch_urad']:.1f} urad, "
              f"roll {out['roll_urad']:.2f} urad, min {out['min_fh_nm']:.2f} nm")
    assert 1.0 < out["fh_nm"] < 30.0 and out["pitch_urad"] > 0
    assert out["load_gf"] == pytest.approx(0.8, rel=1e-3)  # run.dat: f0 = 8e-4 kgf


@pytest.mark.parametrize("args, expect", [
    (["/nonexistent/slider.yaml"], "cannot read"),
    ([FEMTO, "--set", "operating.rpm=-5"], "rpm"),
    ([FEMTO, "--set", "operating.bogus=1"], "bogus"),
    (["--cml", "/tmp"], "rail.dat"),
    ([FEMTO, "--set", "solver.scheme=bogus"], "solver.scheme"),
    ([FEMTO, "--set", "solver.grid=fine"], "solver.grid"),
    ([FEMTO, "--set", "operating.rpm=["], "operating.rpm"),
])
def test_bad_input_names_the_problem(cli_here, args, expect):
    proc = cli_here(["steady", *args])
    assert proc.returncode == 2
    assert expect in proc.stderr, proc.stderr


@pytest.mark.slow
def test_accurate_solver_options_reach_the_solver():
    """solver.scheme = tvd and solver.grid = adaptive (the shipped femto's settings) fly it
    (65 x 65 here) and still balance the 1.5 gf preload; the FH differs from the power-law
    scheme's on the uniform grid (another method)."""
    base = _steady(FEMTO, "--set", "solver.nx=65", "--set", "solver.ny=65", "--set", "solver.scheme=power_law",
                   "--set", "solver.grid=uniform", "--json")
    tvd = _steady(FEMTO, "--set", "solver.nx=65", "--set", "solver.ny=65", "--set", "solver.scheme=tvd",
                  "--set", "solver.grid=adaptive", "--json")
    assert base.returncode == 0 and tvd.returncode == 0, tvd.stderr[-2000:]
    a, b = (json.loads(p.stdout.splitlines()[-1]) for p in (base, tvd))
    assert b["load_gf"] == pytest.approx(1.5, rel=1e-3)
    assert b["fh_nm"] != pytest.approx(a["fh_nm"], rel=1e-6)
