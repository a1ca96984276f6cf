"""Malformed scenario, slider and drive files, generated from the schemas: each one exits 2
with one line naming the file and the field as the file spells it, and no traceback
(issue 10, "Must show": at least 100 inputs). A field added to a schema is fuzzed too."""
import pytest

from conftest import ROOT, SCENARIO
from hdd_sim_ros.core.airbearing.design import slider_file
from hdd_sim_ros.core.config import apply_assignments, load_yaml
from hdd_sim_ros.schemas import node_schemas

FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"
DRIVE = ROOT / "config" / "drives" / "drive_2p5in.yaml"
WRONG_KIND = {"float": "abc", "int": 2.5, "str": 7, "bool": "maybe", "list_str": 7, "list": 3.0, "map": [1]}


def _bad_values(f):
    """(label, value) pairs a field must refuse: the wrong kind, below its range, not a choice."""
    if f.kind in WRONG_KIND:
        yield "kind", WRONG_KIND[f.kind]
    if f.minimum is not None:
        yield "range", f.minimum - 1.0 if f.kind == "float" else int(f.minimum) - 1
    if f.choices:
        yield "choice", "nonsense"


def _scenario_cases():
    for name, schema in node_schemas().items():
        for f in schema.fields:
            for label, value in _bad_values(f):
                yield pytest.param(name, f.name, value, id=f"{name}.{f.name}-{label}")


def _slider_cases():
    for section in slider_file.SCHEMA.values():
        if section.name in ("walls.*", "tfc.map", "operating.disk_zones[]"):
            continue   # need structure around them; their list checks are in test_slider_geometry
        for f in section.fields:
            for label, value in _bad_values(f):
                where = f"rails[1].{f.name}" if section.name == "rails[]" else \
                    (f"{section.name}.{f.name}" if section.name else f.name)
                yield pytest.param(where, value, id=f"{where}-{label}")


def _one_line(proc, *needles):
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


@pytest.mark.slow   # ~240 cases, ~0.1 s each
@pytest.mark.parametrize("node, key, value", list(_scenario_cases()))
def test_malformed_scenario_value_exits_2_naming_file_and_field(cli_here, tmp_path, node, key, value):
    import yaml
    raw = load_yaml(SCENARIO.read_text())
    raw.setdefault(node, {"ros__parameters": {}})["ros__parameters"][key] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(raw))
    proc = cli_here(["run", path, "--layout", "single", "--bag", tmp_path / "run"])
    _one_line(proc, str(path), f"{node}.{key}")


@pytest.mark.slow
@pytest.mark.parametrize("where, value", list(_slider_cases()))
def test_malformed_slider_value_exits_2_naming_file_and_field(cli_here, tmp_path, where, value):
    import yaml
    raw = apply_assignments(load_yaml(FEMTO.read_text()), {where: value})
    path = tmp_path / "bad_slider.yaml"
    path.write_text(yaml.safe_dump(raw))
    proc = cli_here(["steady", path])
    _one_line(proc, str(path), where)


@pytest.mark.slow
@pytest.mark.parametrize("setting, needle", [
    ("disk.rpm=fast", "disk.rpm"), ("disk.n_radial=2.5", "disk.n_radial"), ("diskk.rpm=1", "diskk"),
    ("disk.rmp=1", "disk.rmp"), ("dimple.contact=maybe", "dimple.contact"), ("reduction.haa=-3", "reduction.haa"),
    ("fdb.motor_torsion_nm_rad=-1", "fdb.motor_torsion_nm_rad"), ("haa.nope=1", "haa.nope"),
])
def test_malformed_drive_value_exits_2_naming_file_and_field(cli_here, tmp_path, setting, needle):
    key, _, value = setting.partition("=")
    import yaml
    raw = apply_assignments(load_yaml(DRIVE.read_text()), [setting])
    path = tmp_path / "bad_drive.yaml"
    path.write_text(yaml.safe_dump(raw))
    proc = cli_here(["modes", path])
    _one_line(proc, str(path), needle)


@pytest.mark.slow
@pytest.mark.parametrize("text", ["a: [1, 2", "a: b: c", "\t- x", "- just\n- a list\n", "k: 'open"])
def test_malformed_yaml_exits_2_naming_the_file(cli_here, tmp_path, text):
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    for argv in (["run", path, "--layout", "single", "--bag", tmp_path / "run"], ["steady", path], ["modes", path]):
        _one_line(cli_here(argv), str(path))


def test_fuzz_covers_at_least_100_inputs():
    assert len(list(_scenario_cases())) + len(list(_slider_cases())) >= 100
