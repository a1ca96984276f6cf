"""``hdd-sim critical`` on the real graph (slow): a threshold known from linearity, and resume.

Stand-in with a threshold in closed form: the lumped drive (no ramps) two-way coupled to the
femto film *linearized* at its steady flight (``air_bearing_solver.mode: linear``), at a fixed
step. Structure and film are then one linear system started at rest, so the film's gap change
is proportional to the amplitude at every step, ``h(t; A) = h_s + A g(t)`` (the lumped slider
only translates, so the minimum clearance moves with fh one to one), and the run first fails
where ``min_t h`` reaches the failure clearance h_f:

    A* = A_1 (h_s - h_f) / (h_s - min_t h(t; A_1))

from one calibration run at A_1 per sign (the proportionality itself checked at 2 A_1). The
sweep must bracket A* within its tolerance. Then: a sweep SIGKILLed halfway and rerun runs
only the probes its store lacks (counted), leaves no worker behind, and finds the same result.
"""
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT, cli_env
from hdd_sim_ros import scenario as scn
from hdd_sim_ros.sweep import ProbeSpec, probe_duration_ms, run_probe

pytestmark = pytest.mark.slow

LUMPED = ROOT / "config/scenarios/opshock_lumped_femto.yaml"
PULSE_MS, SETTLE_MS = 0.5, 0.5
A1_G = 100.0
DROP_NM = 2.0            # h_s - h_f: the failure clearance 2 nm below the steady flight
TOLERANCE_G, START_G = 5.0, 100.0
SETS = ["air_bearing_solver.grid=17", "air_bearing_solver.mode=linear",
        "lockstep_clock.participants=[shock_generator, structural_integrator, air_bearing_solver]",
        "structural_integrator.contact_dof=''"]


def _calibrate(tmp, sign, amplitude_g):
    """(steady clearance, minimum clearance) in nm of a run at ``amplitude_g`` that never stops."""
    scenario = scn.apply_overrides(scn.load(LUMPED), SETS + ["air_bearing_solver.failure_clearance_nm=-1000"])
    name = f"cal_{sign}_{amplitude_g:g}"
    spec = ProbeSpec(scenario=scenario, scenario_hash="cal", key=name, label="cal", pulse_ms=PULSE_MS, sign=sign,
                     amplitude_g=amplitude_g, duration_ms=probe_duration_ms(PULSE_MS, settle_ms=SETTLE_MS),
                     out_dir=str(tmp), name=name, namespace=f"/{name}", domain_id=0)
    record = run_probe(spec)
    assert record["outcome"] == "pass", record
    return record["steady_clearance_nm"], record["min_clearance_nm"]


@pytest.fixture(scope="module")
def thresholds(tmp_path_factory):
    """{sign: A*} from the calibration runs (module docstring), with h_f."""
    tmp = tmp_path_factory.mktemp("calibration")
    out = {}
    for sign in ("positive", "negative"):
        h_s, h_1 = _calibrate(tmp, sign, A1_G)
        _, h_2 = _calibrate(tmp, sign, 2 * A1_G)
        assert (h_s - h_2) == pytest.approx(2 * (h_s - h_1), rel=1e-3)   # linear in the amplitude
        out[sign] = A1_G * DROP_NM / (h_s - h_1)
        out["h_f_nm"] = h_s - DROP_NM
    return out


def _critical_command(out, h_f_nm, workers=2):
    return [sys.executable, "-m", "hdd_sim_ros.cli.main", "critical", str(LUMPED), "--pulse-ms", str(PULSE_MS),
            "--sign", "both", "--tolerance-g", str(TOLERANCE_G), "--start-g", str(START_G),
            "--settle-ms", str(SETTLE_MS), "--workers", str(workers), "--out", str(out), "--json",
            *sum((["--set", s] for s in SETS), []), "--set", f"air_bearing_solver.failure_clearance_nm={h_f_nm!r}"]


def _run(cmd):
    proc = subprocess.run(cmd, cwd=ROOT, env=cli_env(), capture_output=True, text=True, timeout=900,
                          stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def full_sweep(thresholds, tmp_path_factory):
    return _run(_critical_command(tmp_path_factory.mktemp("full"), thresholds["h_f_nm"]))


def test_sweep_brackets_the_linear_films_threshold_within_the_tolerance(thresholds, full_sweep):
    assert full_sweep["probe_errors"] == 0 and full_sweep["probes_from_store"] == 0
    for point in full_sweep["points"]:
        a_star = thresholds[point["sign"]]
        lo, hi = point["bracket_g"]
        assert point["status"] == "ok"
        assert lo < a_star <= hi, (point["sign"], a_star, point)
        assert hi - lo <= TOLERANCE_G and a_star - point["critical_g"] <= TOLERANCE_G


def _children(pid):
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_a_sweep_killed_halfway_reruns_only_the_missing_probes(thresholds, full_sweep, tmp_path):
    total = sum(p["n_probes"] for p in full_sweep["points"])
    out = tmp_path / "killed"
    store = out / "probes.jsonl"
    proc = subprocess.Popen(_critical_command(out, thresholds["h_f_nm"]), cwd=ROOT, env=cli_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        if store.exists() and len(store.read_text().splitlines()) >= total // 2:
            break
        time.sleep(0.2)
    assert proc.poll() is None, "the sweep ended before it could be killed halfway"
    workers = _children(proc.pid)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    gone_by = time.monotonic() + 20
    while time.monotonic() < gone_by and any(_alive(p) for p in workers):
        time.sleep(0.2)
    assert not [p for p in workers if _alive(p)], "a worker outlived its killed sweep"
    kept = [json.loads(line) for line in store.read_text().splitlines() if line.strip()]
    kept = [r for r in kept if r["outcome"] in ("pass", "fail")]
    assert 0 < len(kept) < total
    resumed = _run(_critical_command(out, thresholds["h_f_nm"]))
    assert resumed["probes_from_store"] == len(kept)
    assert resumed["probes_run"] == total - len(kept)
    assert [p["critical_g"] for p in resumed["points"]] == [p["critical_g"] for p in full_sweep["points"]]
