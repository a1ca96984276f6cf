"""Malformed scenario, slider and drive files, generated from the schemas, and malformed
shock CSV, npz model and CML case files: each one exits 2 with one line naming the file and
the field (or line, array, header) as the file spells it, and no traceback (issue 10, "Must
show": at least 100 inputs). A field added to a schema is fuzzed too."""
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
    files = len(CSV_CASES) + len(list(_npz_cases())) + len(CML_CASES)
    assert len(list(_scenario_cases())) + len(list(_slider_cases())) + files >= 100


# ------------------------------------------------------------- data files: CSV, npz, CML
CSV_CASES = {   # name: (file text, what the one line must name besides the file)
    "empty": ("", "need at least 2"), "header_only": ("t_s,a\n", "need at least 2"),
    "one_row": ("0,1\n", "need at least 2"), "text_cell": ("0,1\n0.001,abc\n", "column 2 (acceleration)"),
    "nan": ("0,0\n0.001,nan\n", "not finite"), "inf_time": ("0,0\ninf,1\n", "column 1 (time)"),
    "negative_time": ("-0.001,0\n0,1\n0.001,0\n", "column 1 (time)"),
    "decreasing": ("0,0\n0.002,1\n0.001,0\n", "strictly increasing"),
    "repeated": ("0,0\n0.001,1\n0.001,2\n", "strictly increasing"),
    "three_columns": ("0,0,1\n0.001,1,1\n", "expected 2 columns"),
    "one_column": ("0\n0.001\n", "expected 2 columns"),
    "huge": ("0,0\n0.001,1e300\n0.002,0\n", "max_abs_g"), "mixed_header": ("time,1\n0,0\n0.001,1\n", "line 1"),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CSV_CASES))
def test_malformed_shock_csv_exits_2_naming_file_and_line(cli_here, tmp_path, name):
    text, needle = CSV_CASES[name]
    path = tmp_path / f"{name}.csv"
    path.write_text(text)
    proc = cli_here(["run", SCENARIO, "--layout", "single", "--bag", tmp_path / "run", "--set",
                     "shock_generator.shape=tabulated", "--set", f"shock_generator.csv_path={path}"])
    _one_line(proc, str(path), needle)


def _npz_cases():
    import numpy as np
    eye, names = np.eye(2), np.array(["a.uz", "b.uz"])
    good = {"M": eye, "K": 1e6 * eye, "C": 0 * eye, "r": np.ones(2), "dof_names": names}
    yield "not_an_archive", None, "not a valid .npz"
    for key in ("M", "K", "r", "dof_names"):
        yield f"no_{key}", {k: v for k, v in good.items() if k != key}, f"missing array '{key}'"
    yield "K_shape", {**good, "K": np.eye(3)}, "K has shape"
    yield "K_asymmetric", {**good, "K": np.array([[1e6, 1.0], [0.0, 1e6]])}, "K is not symmetric"
    yield "M_nan", {**good, "M": np.array([[np.nan, 0.0], [0.0, 1.0]])}, "NaN"
    yield "M_negative", {**good, "M": -eye}, "positive diagonal"
    yield "r_length", {**good, "r": np.ones(3)}, "r has shape"


@pytest.mark.slow
@pytest.mark.parametrize("name, arrays, needle", list(_npz_cases()), ids=[c[0] for c in _npz_cases()])
def test_malformed_npz_model_exits_2_naming_file_and_array(cli_here, tmp_path, name, arrays, needle):
    import numpy as np
    path = tmp_path / f"{name}.npz"
    if arrays is None:
        path.write_text("not an archive")
    else:
        np.savez(path, **arrays)
    proc = cli_here(["run", SCENARIO, "--layout", "single", "--bag", tmp_path / "run", "--set",
                     "structural_integrator.model=npz", "--set", f"structural_integrator.model_path={path}"])
    _one_line(proc, str(path), needle)


CML_CASES = {   # name: (file, edit of its text, what the line must name besides the file)
    "run_truncated": ("run.dat", lambda t: "\n".join(t.splitlines()[:8]), "'runs' not found"),
    "run_empty": ("run.dat", lambda t: "", "not found"),
    "preload_text": ("run.dat", lambda t: t.replace("8.0000E-004", "eight"), "f0"),
    "rpm_negative": ("run.dat", lambda t: t.replace("1.0000E+004", "-1.0000E+004"), "RPMs"),
    "rail_truncated": ("rail.dat", lambda t: "\n".join(t.splitlines()[:10]), "truncated"),
    "rail_empty": ("rail.dat", lambda t: "", "too short"),
    "length_negative": ("rail.dat", lambda t: t.replace("8.5000E-004      7.0000E-004", "-8.5000E-004      7.0000E-004"),
                        "L: must be a positive"),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CML_CASES))
def test_malformed_cml_case_exits_2_naming_file_and_header(cli_here, tmp_path, name):
    import shutil
    which, edit, needle = CML_CASES[name]
    folder = tmp_path / name
    shutil.copytree(ROOT / "config" / "cml_cases" / "tfc3", folder)
    path = folder / which
    path.write_text(edit(path.read_text(encoding="latin-1")), encoding="latin-1")
    _one_line(cli_here(["steady", "--cml", folder]), str(path), needle)
