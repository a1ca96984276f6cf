"""structural_integrator with ``model: drive``: the FE drive models I-IV in the lockstep graph.

Sources: Fig. 3.3 and section 3.3.1 of the reference (400 G, 2 ms positive half-sine: disk
displacement at the slider equal for models I and III, which share the disk's boundary
conditions; equal for II and IV, whose disk sits on the spindle; different between I and II),
section 3.2 (a positive shock moves the disk toward the slider, -z here). Tolerances: I vs III
to 1e-9 of the peak (the same equations, rounding only), II vs IV within 10 % of the peak
(the actuator's reaction on the base plate couples back weakly), I vs II more than 20 %,
as in test/test_drive_models.py. All runs use a coarse drive (overrides below) and dt 10 us.
"""
import numpy as np
import pytest

from hdd_sim_ros import launcher
from hdd_sim_ros import scenario as scn
from hdd_sim_ros.analysis import histories
from hdd_sim_ros.core.coupled import drive_plant
from hdd_sim_ros.participants.structural import StructuralParticipant
from hdd_sim_ros.core.shock import HalfSine
from hdd_sim_ros.lockstep.protocol import Tick
from hdd_sim_ros.scenario import ScenarioError
from hdd_sim_ros.units import g_to_m_s2, ns_to_s

from conftest import ROOT

COARSE = {"drive.disk.n_radial": 3, "drive.disk.n_theta": 16, "drive.reduction.base": 40,
          "drive.reduction.haa": 30, "drive.base.n_length": 10, "drive.base.n_width": 7,
          "drive.haa.n_across": 3}
MODELS = ("disk", "disk_support", "actuator", "full")
DT_NS = 10_000
STEPS = 300            # 3 ms: the 2 ms pulse and 1 ms after
PULSE = HalfSine(g_to_m_s2(400.0), 2e-3)
SCENARIO = ROOT / "config" / "scenarios" / "shock_models.yaml"


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("drive_cache")


def component(model, cache_dir, **extra):
    return StructuralParticipant({"model": "drive", "drive_model": model, "drive_cache_dir": str(cache_dir),
                                **COARSE, **extra})


def drive_history(comp, steps=STEPS):
    """(steps, 7) positions of OUTPUT_NAMES, driving compute/commit/outputs as the runtime does."""
    out = []   # the shock generator's a(t_{n+1}) (participants/shock_source.py), bit for bit
    for k in range(1, steps + 1):
        a = PULSE.acceleration_m_s2(ns_to_s(k * DT_NS))
        result = comp.compute(Tick(k - 1, 0, k * DT_NS, DT_NS), {"shock_generator": (a,)})
        assert result.final
        comp.commit()
        (topic, msg), = comp.outputs(k * DT_NS)
        assert topic == "structure/displacement"
        out.append(msg.position)
    return np.array(out)


@pytest.fixture(scope="module")
def responses(cache_dir):
    return {model: drive_history(component(model, cache_dir)) for model in MODELS}


@pytest.mark.slow
def test_fig_3_3_models_I_III_share_the_disk_response_and_II_IV_nearly(responses):
    w = {m: r[:, drive_plant.OUTPUT_NAMES.index("disk_at_slider_w")] for m, r in responses.items()}
    peak = np.abs(w["disk"]).max()
    assert peak > 0
    assert np.abs(w["disk"] - w["actuator"]).max() < 1e-9 * peak
    assert np.abs(w["disk_support"] - w["full"]).max() < 0.10 * np.abs(w["full"]).max()
    assert np.abs(w["disk"] - w["disk_support"]).max() > 0.20 * peak


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_positive_shock_moves_the_disk_toward_the_slider(responses, model):
    """Section 3.2: the disk's largest excursion under a positive shock is toward the slider (-z)."""
    w = responses[model][:, drive_plant.OUTPUT_NAMES.index("disk_at_slider_w")]
    assert w[np.argmax(np.abs(w))] < 0


@pytest.mark.slow
def test_suspension_changes_the_slider_motion_not_the_disk_motion(responses):
    """Section 3.3.1 / Fig. 3.4: I and III differ in the slider's response (pivot on the base
    plate in III) although their disk responses are equal; more than 1 % of the peak."""
    s = {m: r[:, drive_plant.OUTPUT_NAMES.index("slider_uz")] for m, r in responses.items()}
    assert np.abs(s["disk"] - s["actuator"]).max() > 0.01 * np.abs(s["disk"]).max()


def test_constructing_does_not_build_and_publishes_rest(cache_dir, monkeypatch):
    """The launcher's check constructs every component: that must not build the drive model."""
    monkeypatch.setattr(drive_plant, "build_plant", lambda *a, **k: pytest.fail("built in the constructor"))
    comp = component("full", cache_dir)
    (_, msg), = comp.outputs(0)
    assert list(msg.name) == list(drive_plant.OUTPUT_NAMES)
    assert list(msg.position) == [0.0] * 7


@pytest.mark.slow
def test_cached_model_is_loaded_and_gives_identical_steps(cache_dir, responses, monkeypatch):
    """A second construction in a fresh process state loads the cache file: bit-identical history."""
    monkeypatch.setattr(drive_plant, "_assemble_plant", lambda spec: pytest.fail("rebuilt despite the cache"))
    np.testing.assert_array_equal(drive_history(component("disk", cache_dir), steps=50), responses["disk"][:50])


def test_cache_key_follows_the_drive_config(cache_dir):
    a = component("disk", cache_dir).spec
    b = component("disk", cache_dir, **{"drive.disk.rpm": 7200}).spec
    c = component("full", cache_dir).spec
    assert len({drive_plant.cache_key(s) for s in (a, b)}) == 2
    assert drive_plant.cache_key(a) == drive_plant.cache_key(component("disk", cache_dir).spec)
    assert c.model == "full" and b.config.disk.rpm == 7200


def _coarse_scenario(cache_dir, extra=()):
    sets = [f"structural_integrator.{k}={v}" for k, v in COARSE.items()]
    return scn.apply_overrides(scn.load(SCENARIO), [
        "lockstep_clock.dt_us=10", "lockstep_clock.duration_ms=0.6", "structural_integrator.drive_model=disk",
        f"structural_integrator.drive_cache_dir={cache_dir}", *sets, *extra])


@pytest.mark.slow
def test_launcher_run_records_the_seven_outputs(tmp_path, cache_dir, responses):
    """Through launcher.run_single and the bag: the histories equal the direct component steps."""
    result = launcher.run_single(_coarse_scenario(cache_dir), tmp_path / "bag", "/drive_run")
    assert result.ok, result.reason
    h = histories(tmp_path / "bag")
    for i, name in enumerate(drive_plant.OUTPUT_NAMES):
        t, v = h[f"structure/{name}"]
        assert t[0] == 0.0 and v[0] == 0.0     # the state at rest before the first step
        np.testing.assert_array_equal(v[1:], responses["disk"][:len(v) - 1, i])


@pytest.mark.slow
def test_top_ramp_caps_the_disk_at_the_ramp_node(tmp_path, cache_dir):
    """Rigid top ramp 20 um from the disk (the coarse disk alone moves ~150 um there): the disk
    at the ramp never passes -gap (1e-9 relative), and the ramp pushes (force > 0 along +z)."""
    gap_um = 20.0
    s = _coarse_scenario(cache_dir, [
        "structural_integrator.contact_dof=disk_at_ramp", f"ramp_contact_monitor.gap_um={gap_um}",
        "lockstep_clock.participants=[shock_generator, structural_integrator, ramp_contact_monitor]"])
    result = launcher.run_single(s, tmp_path / "bag", "/drive_ramp")
    assert result.ok, result.reason
    h = histories(tmp_path / "bag")
    w = h["structure/disk_at_ramp_w"][1]
    assert w.min() >= -gap_um * 1e-6 * (1 + 1e-9)
    assert w.min() < -0.99 * gap_um * 1e-6
    assert h["contact_force/top"][1].max() > 0


@pytest.mark.parametrize("params, needles", [
    ({"drive_model": "fulll"}, ("structural_integrator.drive_model", "disk, disk_support, actuator, full")),
    ({"drive_path": "config/drives/no_such_drive.yaml"}, ("structural_integrator.drive_path", "no_such_drive.yaml")),
    ({"drive.disk.rmp": 7200}, ("structural_integrator.drive.disk.rmp", "drive_2p5in.yaml", "unknown key; valid:", "rpm")),
    ({"drive.diskk.rpm": 7200}, ("structural_integrator.drive.diskk.rpm", "diskk: unknown section; valid: disk")),
    ({"drive.reduction.haa": -3}, ("structural_integrator.drive", "reduction.haa", ">= 0")),
    ({"contact_dof": "disk_edge"}, ("structural_integrator.contact_dof", "disk_at_ramp")),
    ({"output_dofs": ["slider"]}, ("structural_integrator.output_dofs", "slider_uz")),
    ({"model": "lumped", "drive.disk.rpm": 7200}, ("structural_integrator.drive.disk.rpm", "model: drive")),
], ids=["unknown_model", "missing_file", "misspelt_key", "unknown_section", "negative_masters",
        "contact_point", "output_name", "override_without_drive"])
def test_bad_drive_input_names_the_field(params, needles):
    with pytest.raises(ScenarioError) as err:
        StructuralParticipant({"model": "drive", **params})
    for needle in needles:
        assert needle in str(err.value), str(err.value)


def test_bad_drive_model_on_the_command_line_is_a_clean_error(cli_here, tmp_path):
    proc = cli_here(["run", SCENARIO, "--layout", "single", "--bag", tmp_path / "run",
                     "--set", "structural_integrator.drive_model=model5"])
    assert proc.returncode == 2, proc.stderr
    assert "structural_integrator.drive_model" in proc.stderr and "disk_support" in proc.stderr


@pytest.mark.slow
def test_processes_and_single_layouts_record_identical_drive_histories(run_cli, tmp_path, cache_dir):
    """DESIGN.md invariant (same scenario, same numbers whatever the layout), with the ramp
    coupled so the contact data crosses processes: every history equal bit for bit."""
    sets = [f"structural_integrator.{k}={v}" for k, v in COARSE.items()] + [
        "lockstep_clock.dt_us=10", "lockstep_clock.duration_ms=0.4", "structural_integrator.drive_model=actuator",
        f"structural_integrator.drive_cache_dir={cache_dir}", "structural_integrator.contact_dof=disk_at_ramp",
        "ramp_contact_monitor.gap_um=5",
        "lockstep_clock.participants=[shock_generator, structural_integrator, ramp_contact_monitor]"]
    runs = {}
    for layout in ("single", "processes"):
        proc = run_cli(["run", SCENARIO, "--layout", layout, "--bag", tmp_path / layout,
                        *[arg for s in sets for arg in ("--set", s)]], timeout=120)
        assert proc.returncode == 0, proc.stderr[-3000:]
        runs[layout] = histories(tmp_path / layout / "bag")
    single, processes = runs["single"], runs["processes"]
    assert set(single) == set(processes) and "contact_force/top" in single
    assert single["contact_force/top"][1].max() > 0
    for key in single:
        np.testing.assert_array_equal(single[key][0], processes[key][0], err_msg=key)
        np.testing.assert_array_equal(single[key][1], processes[key][1], err_msg=key)


@pytest.mark.slow
def test_fig3_3_example_runs_the_four_models_and_writes_both_figures(tmp_path, cache_dir):
    """examples/fig3_3_models.py, small: four launcher runs, I == III at the slider, two PNGs."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("fig3_3_models", ROOT / "examples" / "fig3_3_models.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    extra = [f"structural_integrator.{k}={v}" for k, v in COARSE.items()] + [
        "lockstep_clock.dt_us=10", "lockstep_clock.duration_ms=0.6", f"structural_integrator.drive_cache_dir={cache_dir}"]
    results = example.run_models(tmp_path, extra)
    assert set(results) == set(MODELS)
    w_I, w_III = results["disk"][1], results["actuator"][1]
    assert np.abs(w_I - w_III).max() <= 1e-9 * np.abs(w_I).max()
    for path in example.plot(results, tmp_path):
        assert path.stat().st_size > 10_000 and path.read_bytes()[:4] == b"\x89PNG"
