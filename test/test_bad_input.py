"""Bad input gets a clear message naming the field (exit code 2), never a traceback.

The checks run ``hdd-sim`` in this process (``cli_here``: an escaping exception fails the
test); one case runs as a real process to show the same from outside."""
import pytest

from conftest import SCENARIO


def _expect_error(cli_here, tmp_path, extra, *needles, scenario=SCENARIO):
    proc = cli_here(["run", scenario, "--layout", "single", "--bag", tmp_path / "run", *extra])
    assert proc.returncode == 2, proc.stderr
    for needle in needles:
        assert needle in proc.stderr, proc.stderr
    return proc.stderr


@pytest.mark.parametrize("assignment, needles", [
    ("ramp_contact_monitor.gap_um=-5", ("ramp_contact_monitor.gap_um", "must be > 0")),
    ("shock_generator.amplitude_g=abc", ("shock_generator.amplitude_g", "expected a number")),
    ("shock_generator.amplitud_g=3", ("shock_generator.amplitud_g", "valid: shape")),
    ("shock_generator.shape=square", ("shock_generator.shape", "half_sine")),
    ("structural_integrator.contact_dof=disk_edge", ("structural_integrator.contact_dof", "disk_edge")),
    ("structural_integrator.output_dofs=[disk, slider]", ("structural_integrator.output_dofs", "disk")),
    ("lockstep_clock.participants=[shock_generator, air_gun]", ("lockstep_clock.participants", "air_gun")),
    ("lockstep_clock.dt_us=0", ("lockstep_clock.dt_us",)),
    ("ramp_contact_monitor.top=rubber", ("ramp_contact_monitor.top", "deformable")),
])
def test_bad_value_names_the_field(cli_here, tmp_path, assignment, needles):
    _expect_error(cli_here, tmp_path, ["--set", assignment], *needles)


def test_missing_field_names_it(cli_here, tmp_path):
    text = SCENARIO.read_text().replace("    duration_ms: 4.0\n", "")
    scenario = tmp_path / "no_duration.yaml"
    scenario.write_text(text)
    _expect_error(cli_here, tmp_path, [], "lockstep_clock.duration_ms", "missing", scenario=scenario)


def test_unreadable_csv_names_the_file(cli_here, tmp_path):
    _expect_error(cli_here, tmp_path, ["--set", "shock_generator.shape=tabulated", "--set",
                                      f"shock_generator.csv_path={tmp_path / 'nope.csv'}"], "nope.csv")


def test_unreadable_npz_names_the_file(cli_here, tmp_path):
    bad = tmp_path / "model.npz"
    bad.write_text("not an npz archive")
    _expect_error(cli_here, tmp_path, ["--set", "structural_integrator.model=npz", "--set",
                                      f"structural_integrator.model_path={bad}"], "model.npz")


def test_bag_path_that_is_not_writable(cli_here, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    proc = cli_here(["run", SCENARIO, "--layout", "single", "--bag", blocker / "run"])
    assert proc.returncode == 2 and "--bag" in proc.stderr, proc.stderr


def test_malformed_set_and_missing_scenario(cli_here, tmp_path):
    _expect_error(cli_here, tmp_path, ["--set", "amplitude_g"], "NODE.PARAM=VALUE")
    _expect_error(cli_here, tmp_path, [], "cannot read", scenario=tmp_path / "missing.yaml")


@pytest.mark.slow
def test_bad_value_in_a_real_process_exits_2_without_traceback(run_cli, tmp_path):
    proc = run_cli(["run", SCENARIO, "--layout", "single", "--bag", tmp_path / "run",
                    "--set", "ramp_contact_monitor.gap_um=-5"], timeout=60)
    assert proc.returncode == 2 and "ramp_contact_monitor.gap_um" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
