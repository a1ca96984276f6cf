"""``hdd-sim transition``: a zoned disk flown end to end (coarse and short), its JSON, the
history file, the plot and the errors. The physics behind it is in test_bpm_dynamics.py."""
import json
import subprocess
import sys

import pytest

from conftest import ROOT, cli_env

FEMTO = str(ROOT / "config/sliders/femto_multidepth.yaml")


def _transition(*args):
    return subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "transition", *args], cwd=ROOT,
                          env=cli_env(), capture_output=True, text=True, timeout=600, stdin=subprocess.DEVNULL)


@pytest.mark.slow
def test_transition_records_clearance_and_attitude_across_zones(tmp_path):
    """3 deg of islands (recess 0.75) then 2 deg smooth, 17 x 17, 30 steps of 1 us: the
    slider starts wholly on zone 0 (the data wedge is longer than the slider's 2.4 deg) and
    the smooth zone reaches it after ~13 us (the zone geometry of bpm/zones.py): the
    slider holds its steady flight (1e-4 nm) until then and moves once the leading part is
    over the smooth zone (pitch change > 0.01 urad)."""
    hist = tmp_path / "h.json"
    run = _transition(FEMTO, "--zones", "3:2/14.1/25", "2:smooth", "--grid", "17", "--dt-us", "1",
                      "--duration-us", "30", "--json", "--out", str(hist), "--plots", str(tmp_path))
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout)
    assert out["steps"] == 30 and [z["pattern"] is None for z in out["zones"]] == [False, True]
    h = json.loads(hist.read_text())["history"]
    assert len(h["t_us"]) == 31 and h["zone_share"][0] == [1.0, 0.0]
    assert h["zone_share"][-1][1] > 0.2
    before = [k for k, sh in enumerate(h["zone_share"]) if sh[1] == 0.0]
    assert 8 < len(before) < 20, before
    c0, p0 = h["min_clearance_nm"][0], h["pitch_urad"][0]
    assert max(abs(h["min_clearance_nm"][k] - c0) for k in before) < 1e-4
    assert abs(h["pitch_urad"][-1] - p0) > 0.01
    assert (tmp_path / "transition.png").stat().st_size > 10_000


@pytest.mark.slow
def test_bad_zones_are_named():
    for args, text in [(["--zones", "3:2/14/25", "0:smooth"], "disk_zones[1].wedge_deg: must be > 0"),
                       (["--zones", "300:2/14/25", "100"], "the zones would overlap"),
                       (["--zones", "3:2/x/25"], "--zones"),
                       (["--zones", "3:2/14/25:taylor"], "--zones"),
                       ([], "give the zones"),
                       (["--zones", "3:20/14/25", "2"], "disk_zones[0].pattern.height_nm: 20 nm is taller")]:
        run = _transition(FEMTO, "--grid", "17", "--duration-us", "2", "--dt-us", "1", *args)
        assert run.returncode == 2, (args, run.stderr[-1000:])
        assert text in run.stderr and "Traceback" not in run.stderr, (args, run.stderr[-1000:])
