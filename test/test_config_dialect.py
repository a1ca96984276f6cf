"""One configuration dialect (issue 10 item 5): YAML 1.2 numbers everywhere, unknown sections
and keys refused with the valid ones, messages naming the file and the field as the file
spells it, and every validated option reaching its consumer.

The reach tests are systematic: they walk the schemas, so a field added later is covered
without editing them (a field no consumer uses fails them)."""
import math

import pytest

from conftest import ROOT, SCENARIO
from hdd_sim_ros import scenario as scn
from hdd_sim_ros.core.airbearing.design import slider_file
from hdd_sim_ros.core.airbearing.steady import fly
from hdd_sim_ros.core.config import ConfigError, apply_assignments, load_yaml, parse_value

FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"
COARSE = {"solver.preset": "coarse", "solver.nx": 33, "solver.ny": 33, "solver.scheme": "power_law",
          "solver.grid": "uniform"}


@pytest.mark.parametrize("text, value", [("4e2", 400.0), ("1e-3", 1e-3), ("-2E+2", -200.0), ("1.5", 1.5),
                                         ("3", 3), (".inf", math.inf), ("x1e3", "x1e3"), ("[a, 4e2]", ["a", 400.0])])
def test_yaml_1_2_numbers_in_files_and_set_values(text, value):
    assert load_yaml(f"k: {text}")["k"] == value
    assert parse_value(text) == value


def test_set_amplitude_4e2_is_400(tmp_path):
    from hdd_sim_ros import launcher
    scenario = scn.apply_overrides(scn.load(SCENARIO), ["shock_generator.amplitude_g=4e2"])
    _, components = launcher.check(scenario)
    assert components["shock_generator"].cfg["amplitude_g"] == 400.0


def test_misspelt_section_is_an_error_naming_file_and_valid_sections(cli_here, tmp_path):
    path = tmp_path / "typo.yaml"
    path.write_text(SCENARIO.read_text().replace("shock_generator:\n", "shock_generater:\n"))
    proc = cli_here(["run", path, "--layout", "single", "--bag", tmp_path / "run"])
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    for needle in (str(path), "shock_generater: unknown section", "valid: shock_generator"):
        assert needle in line, line


def test_set_error_names_the_set_not_the_file(cli_here, tmp_path):
    proc = cli_here(["run", SCENARIO, "--layout", "single", "--bag", tmp_path / "run",
                     "--set", "ramp_contact_monitor.gap_um=-5"])
    assert proc.returncode == 2
    assert "--set ramp_contact_monitor.gap_um=-5: ramp_contact_monitor.gap_um: must be > 0" in proc.stderr


def test_slider_messages_use_the_file_names_and_units():
    with pytest.raises(ConfigError, match=r"slider file .*femto_multidepth.yaml: slider.width_mm: must be > 0, got -1"):
        slider_file.load_slider(FEMTO, {"slider.width_mm": -1})


def test_reynolds_tolerance_reaches_the_reynolds_solver():
    """Issue 10: FH was identical at 1e-2 and 1e-12 (the option never left the file)."""
    fh = {tol: fly.fly_case(fly.load_case(FEMTO, None, {**COARSE, "solver.reynolds_tolerance": tol})).fh_m
          for tol in (1e-2, 1e-12)}
    assert fh[1e-2] != fh[1e-12]
    assert abs(fh[1e-2] - fh[1e-12]) < 1e-4 * fh[1e-12]   # both converged: the loose one barely off


# -- every slider-file field reaches the case (or, for solver options, the solver's arguments) ----
NOT_CONSUMED = {("", "description"): "free text for the reader of the file",
                ("operating.air", "standard_air"): "switches the other air keys on and off: "
                                                   "test_standard_air_switch_reaches_the_conditions"}
CONTEXT = {   # what a section needs around a field so that the field is valid at all
    "operating.air": {"operating.air": {"standard_air": False, "ambient_kpa": 101.325, "mean_free_path_nm": 68.0,
                                        "viscosity_pa_s": 1.8e-5}},
    "operating.air.temperature_c": {"operating.air": {"standard_air": True}},
    "operating.air.standard_air": {"operating.air": {}},
    "operating.disk_pattern": {"operating.disk_pattern": {"height_nm": 1.0, "island_diameter_nm": 18.0,
                                                          "pitch_nm": 25.0}},
    "operating.disk_pattern.taylor_order": {"operating.disk_pattern": {"height_nm": 1.0, "island_diameter_nm": 18.0,
                                                                       "pitch_nm": 25.0, "method": "taylor"}},
    "tfc": {"tfc": {"peak_nm": 2.0, "center_mm": [0.84, 0.35], "radius_um": [20.0, 20.0]}},
    "solver.preset": {"solver": {}},   # the file's own nx, ny, scheme, grid win over any preset
    "operating.disk_zones[]": {"operating.disk_zones": [{"wedge_deg": 10.0}, {"wedge_deg": 350.0}]},
    **{f"solver.{k}": {"solver": {"grid": "local"}} for k in ("criterion", "ratio", "levels", "cut_faces")},   # local mesh only
}
CANDIDATES = {"float": (0.37, 1.3, 0.05, 3.0, 25.0, 50.0), "int": (5, 2, 3, 1, 65), "bool": (True, False),
              "str": ("renamed",)}


def _scalar_fields():
    for section in slider_file.SCHEMA.values():
        for f in section.fields:
            if f.kind in CANDIDATES or f.choices:
                yield section.name, f


def _where(section, key):
    if section == "rails[]":
        return f"rails[1].{key}"
    if section == "operating.disk_zones[]":
        return f"operating.disk_zones[0].{key}"
    if section == "walls.*":
        return None
    return f"{section}.{key}" if section else key


def _raw(section, key):
    raw = load_yaml(FEMTO.read_text())
    context = CONTEXT.get(f"{section}.{key}", CONTEXT.get(section, {}))
    for path, body in context.items():
        raw = apply_assignments(raw, {path: body})
    return raw


def _consumed(case):
    """What the solver gets from a case: geometry, conditions, forces, name and fly_case's arguments."""
    from hdd_sim_ros.core.airbearing.steady import local_flight
    seen = {}
    original, original_local = fly.solve_attitude, local_flight.solve_attitude_local
    fly.solve_attitude = lambda geometry, conditions, **kwargs: seen.update(kwargs)
    local_flight.solve_attitude_local = lambda geometry, conditions, local, **kwargs: seen.update(kwargs, local=local)
    try:
        fly.fly_case(case)
    finally:
        fly.solve_attitude, local_flight.solve_attitude_local = original, original_local
    return case.geometry, case.conditions, case.forces, case.name, repr(sorted(seen.items(), key=str))


@pytest.mark.parametrize("section, f", list(_scalar_fields()), ids=lambda v: getattr(v, "name", v))
def test_every_slider_field_reaches_its_consumer(section, f):
    if (section, f.name) in NOT_CONSUMED:
        pytest.skip(NOT_CONSUMED[(section, f.name)])
    where = _where(section, f.name)
    if where is None:   # wall profiles are lists (distance, recess) only
        assert all(g.kind == "list" for g in slider_file.SCHEMA[section].fields)
        return
    raw = _raw(section, f.name)
    base = _consumed(slider_file.case_from_dict(raw))
    tried = []
    for value in f.choices or CANDIDATES[f.kind]:
        try:
            case = slider_file.case_from_dict(apply_assignments(raw, {where: value}))
        except ValueError as exc:
            tried.append(f"{value!r}: {exc}")
            continue
        if _consumed(case) != base:
            return
        tried.append(f"{value!r}: no change")
    pytest.fail(f"{where}: no valid value changed what the solver gets ({'; '.join(tried)})")


def test_standard_air_switch_reaches_the_conditions():
    given = {"standard_air": False, "ambient_kpa": 101.325, "mean_free_path_nm": 50.0, "viscosity_pa_s": 1.9e-5}
    air = {flag: slider_file.case_from_dict(apply_assignments(load_yaml(FEMTO.read_text()), {"operating.air": body}))
           .conditions.air for flag, body in ((False, given), (True, {"standard_air": True}))}
    assert air[False] != air[True]


# -- every scenario field is read by the code that consumes it ----------------------------------
class _ReadRecorder(dict):
    """A checked section that notes which keys its consumer reads."""

    def __init__(self, section, values, seen):
        super().__init__(values)
        self._section, self._seen = section, seen

    def __getitem__(self, key):
        self._seen.add((self._section, key))
        return super().__getitem__(key)

    def get(self, key, default=None):
        self._seen.add((self._section, key))
        return super().get(key, default)


def _variants(tmp_path):
    """Scenarios that together use every option: the default shock and the coupled film run (a
    few steps each), and constructions of the other model sources, shapes and modes."""
    csv = tmp_path / "pulse.csv"
    csv.write_text("0.0,0.0\n1e-4,10.0\n2e-4,0.0\n")
    import numpy as np
    from sensor_msgs.msg import Imu

    from hdd_sim_ros.lockstep.clock import clock_config
    npz = tmp_path / "mass.npz"
    np.savez(npz, M=[[1.0]], K=[[1.0]], r=[1.0], dof_names=["mass"])
    short = ["lockstep_clock.duration_ms=0.005"]
    runs = [(SCENARIO, short + ["lockstep_clock.min_dt_us=0.5", "ramp_contact_monitor.refine_within_um=1e6"]),
            (ROOT / "config" / "scenarios" / "opshock_lumped_femto.yaml",
             short + ["air_bearing_solver.grid=17", "air_bearing_solver.near_contact_dt_us=0.5",
                      "air_bearing_solver.failure_clearance_nm=1e6"])]   # fails at once: stop_on_failure read

    def live(component):   # the clock rule and one sample
        component.check_clock(clock_config({"participants": ["shock_generator"], "duration_ms": 1.0})[0])
        from test_live_checks import LAB, FakeBus
        component.attach(FakeBus(), retry=lambda: None)
        component.live.on_sample(Imu(), LAB, 0.0)
    builds = [
        ("shock_generator", {"shape": "tabulated", "csv_path": str(csv), "accel_unit": "g"}, None),
        ("shock_generator", {"shape": "live"}, live),
        ("structural_integrator", {"model": "drive", "drive_cache_dir": str(tmp_path)}, None),
        ("structural_integrator", {"model": "npz", "model_path": str(npz)}, None),
        ("ramp_contact_monitor", {"top": "deformable", "bottom": "deformable"}, None),
        ("air_bearing_solver", {"slider": str(FEMTO), "mode": "steady"}, None),
    ]
    return runs, builds


@pytest.mark.slow
def test_every_scenario_field_is_read_by_its_consumer(tmp_path, monkeypatch):
    """For every field of every node's schema (hdd_sim_ros.schemas), some scenario's run or
    set-up reads it: a field validated and then dropped fails here, whoever adds it."""
    from hdd_sim_ros import launcher
    from hdd_sim_ros.core.config.schema import Section
    from hdd_sim_ros.participants import PARTICIPANTS
    from hdd_sim_ros.schemas import node_schemas
    seen = set()
    parse = Section.parse
    monkeypatch.setattr(Section, "parse", lambda self, params, prefix=None:
                        _ReadRecorder(self.name, parse(self, params, prefix), seen))
    runs, builds = _variants(tmp_path)
    for k, (path, sets) in enumerate(runs):
        scenario = scn.apply_overrides(scn.load(path), sets)
        result = launcher.run_single(scenario, tmp_path / f"bag{k}", f"/reach{k}")
        assert result.ok, result.reason
    for name, params, poke in builds:
        component = PARTICIPANTS[name](params)
        if poke is not None:
            poke(component)
    launcher_only = {"bag_recorder": {"bag_path", "expect_topics", "step_topics", "ack_every_steps"},
                     "lockstep_clock": {"autostart", "advance_steps", "observers", "result_path", "recorder",
                                        "heartbeat_path"}}   # the node processes' own (nodes/*.py)
    unread = [f"{name}.{f.name}" for name, schema in node_schemas().items() for f in schema.fields
              if (name, f.name) not in seen and f.name not in launcher_only.get(name, ())]
    assert not unread, f"validated but never read by their consumer: {', '.join(unread)}"


@pytest.mark.parametrize("where, value, needle", [
    ("rails[1].polygon_mm", [[0.1, 0.1], [0.2, 0.1]], "rails[1] ('leading_pad').polygon_mm: needs >= 3 vertices"),
    ("rails[1].polygon_mm", [[0.1, 0.1], [0.9, 0.1], [0.2, 0.3]], "rails[1] ('leading_pad').polygon_mm[1]: vertex"),
])
def test_geometry_messages_use_the_file_names(where, value, needle):
    with pytest.raises(ConfigError) as err:
        slider_file.load_slider(FEMTO, {where: value})
    assert needle in str(err.value) and str(FEMTO) in str(err.value), str(err.value)


PATTERN = {"height_nm": 2.0, "island_diameter_nm": 18.0, "pitch_nm": 25.0}
PICO = ROOT / "config" / "sliders" / "pico_taper_flat.yaml"


def test_the_accurate_default_is_the_local_mesh_and_graded_where_it_cannot_fly():
    """A design that names no grid gets the local mesh (issue 12, config/sliders/README.md
    Accuracy); a bit-patterned disk, which the local mesh does not model, the graded preset;
    a local-mesh key given for such a case is named, not dropped."""
    presets = slider_file.SOLVER_PRESETS
    plain = fly.load_case(slider=PICO)
    assert fly.solver_settings(plain) == {**presets["accurate"], **plain.solver}
    assert fly.solver_settings(plain)["grid"] == "local"
    patterned = fly.load_case(slider=PICO, overrides={"operating.disk_pattern": PATTERN})
    assert fly.solver_settings(patterned) == {**presets["graded"], **patterned.solver}
    # refused when the file is read, naming the file and the field
    with pytest.raises(ValueError, match=r"pico_taper_flat.yaml: solver\.levels: an option of the local mesh, but a "
                                         r"bit-patterned disk"):
        fly.load_case(slider=PICO, overrides={"operating.disk_pattern": PATTERN, "solver.levels": 3})
    with pytest.raises(ValueError, match=r"pico_taper_flat.yaml: solver\.grid: local does not model a bit-patterned"):
        fly.load_case(slider=PICO, overrides={"operating.disk_pattern": PATTERN, "solver.grid": "local"})
    assert fly.solver_settings(fly.load_case(slider=PICO, overrides={"solver.preset": "graded"}))["grid"] == "adaptive"


def test_a_tensor_grid_caller_gets_a_tensor_grid_flight_under_the_local_default():
    """The coupled air-bearing node's transient film needs its steady start on a tensor grid
    (fly_case(tensor=True), participants/air_bearing.py): the default's local mesh is then
    not used, the caller's grid is."""
    case = fly.load_case(slider=PICO, overrides={"solver.preset": "accurate"})
    r = fly.fly_case(case, tensor=True, grid=(33, 33), scheme="tvd", grid_options={})
    assert r.converged and r.local_mesh is None and tuple(r.grid) == (33, 33)
