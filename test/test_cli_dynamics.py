"""``hdd-sim dynamics``: a tap test of a shipped design end to end (coarse and short), its
JSON, plots and errors. The physics behind it is tested in test_slider_dynamics.py and
test_modal_id.py."""
import json
import subprocess
import sys

import pytest

from conftest import ROOT, cli_env

FEMTO = str(ROOT / "config/sliders/femto_multidepth.yaml")


def _dynamics(*args):
    return subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "dynamics", *args], cwd=ROOT,
                          env=cli_env(), capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)


@pytest.mark.slow
def test_tap_test_reports_air_bearing_modes_and_writes_plots(tmp_path):
    run = _dynamics(FEMTO, "--grid", "17", "--duration-us", "30", "--modes", "2", "--json",
                    "--plots", str(tmp_path))
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout)
    assert out["steps"] == 600 and out["grid"] == {"nx": 17, "ny": 17}
    assert 5.0 < out["steady"]["fh_nm"] < 20.0
    modes = out["modes"]
    assert modes, out
    # air-bearing modes of a femto slider lie at 1e2 kHz (reference Fig. 6.12: 177, 188, 362 kHz)
    assert all(50.0 < m["frequency_khz"] < 1000.0 for m in modes), modes
    assert all(m["label"] in ("pitch", "roll", "vertical") for m in modes)
    assert 0.0 < out["min_gap_nm"] < out["steady"]["fh_nm"] + 5.0
    for name in ("tap_response.png", "tap_spectrum.png"):
        assert (tmp_path / name).stat().st_size > 10_000


@pytest.mark.parametrize("args, text", [(["--grid", "3"], "--grid"), (["--dt-us", "-1"], "--dt-us"),
                                        (["--duration-us", "1"], "too short"), (["--set", "operating.rpm=-5"], "rpm")])
def test_bad_arguments_are_named(cli_here, args, text):
    run = cli_here(["dynamics", FEMTO, *args])
    assert run.returncode == 2, (args, run.stderr[-1000:])
    assert text in run.stderr, (args, run.stderr[-1000:])
