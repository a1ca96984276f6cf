"""Critical-shock sweeps (issue 11): the search, the store, the engine on dask, the CLI's checks.

The stand-in probe here has its failure threshold in closed form (:func:`stand_in_threshold_g`,
its own definition), so "found within the tolerance" is exact: the threshold lies in the
reported bracket, whose width is at most the tolerance. The graph stand-in with a threshold
known from linearity is in test/test_critical_graph.py (slow).
"""
import math
import socket
import subprocess
import sys

import pytest

from conftest import ROOT, cli_env
from hdd_sim_ros.sweep import (CriticalSearch, ResultStore, SearchOptions, SweepSettings, make_point, point_summary,
                               probe_duration_ms, probe_key, run_sweep, scenario_hash, table_lines,
                               write_critical_plot)

LUMPED = ROOT / "config/scenarios/opshock_lumped_femto.yaml"


def stand_in_threshold_g(pulse_ms, sign):
    """The stand-in interface fails at and above 300 G + 400 G/ms x pulse width, 150 G more for a
    negative shock (a made-up curve shaped like Figs. 3.18/3.19: rising with pulse width)."""
    return 300.0 + 400.0 * pulse_ms + (150.0 if sign == "negative" else 0.0)


def stand_in_probe(spec):
    """A probe whose outcome is the closed-form threshold's (no run)."""
    failed = spec.amplitude_g >= stand_in_threshold_g(spec.pulse_ms, spec.sign)
    return {"key": spec.key, "scenario_hash": spec.scenario_hash, "label": spec.label, "pulse_ms": spec.pulse_ms,
            "sign": spec.sign, "amplitude_g": spec.amplitude_g, "attempt": spec.attempt,
            "outcome": "fail" if failed else "pass", "wall_s": 0.01, "domain_id": spec.domain_id,
            "namespace": spec.namespace, "failure": {"mechanism": "crush"} if failed else None}


def flaky_probe(spec):
    """The stand-in, but the first attempt at every amplitude above 1000 G crashes."""
    if spec.attempt == 1 and spec.amplitude_g > 1000.0:
        return {**stand_in_probe(spec), "outcome": "error", "reason": "stand-in crash", "log": "/nowhere.log"}
    return stand_in_probe(spec)


def broken_probe(spec):
    """Every attempt at 1000 G crashes."""
    if spec.amplitude_g == 1000.0:
        return {**stand_in_probe(spec), "outcome": "error", "reason": "stand-in crash", "log": "/nowhere.log"}
    return stand_in_probe(spec)


def _search(threshold, options):
    s = CriticalSearch(options)
    while (a := s.next_amplitude()) is not None:
        s.record(a, a >= threshold)
    return s


@pytest.mark.parametrize("threshold", [12.0, 137.0, 999.99, 1000.0, 1000.01, 4321.0, 19999.0])
def test_bisection_brackets_a_known_threshold_within_the_tolerance(threshold):
    options = SearchOptions(tolerance_g=25.0)
    s = _search(threshold, options)
    assert s.lo < threshold <= s.hi
    assert s.hi - s.lo <= options.tolerance_g
    assert threshold - s.lo <= options.tolerance_g
    # bracket: the start, then doublings (capped at max_g) until one fails; then halvings of
    # the bracket to the tolerance
    bracket, lo = [options.start_g], 0.0
    while bracket[-1] < threshold:
        lo = bracket[-1]
        bracket.append(min(2 * lo, options.max_g))
    width = bracket[-1] - lo
    assert len(s.probes) == len(bracket) + math.ceil(math.log2(width / options.tolerance_g))


def test_a_point_that_survives_the_range_is_reported_above_it():
    s = _search(1e9, SearchOptions(max_g=5000.0))
    assert s.done and s.above_range and s.hi is None and s.lo == 5000.0
    assert [a for a, _ in s.probes] == [1000.0, 2000.0, 4000.0, 5000.0]


@pytest.mark.parametrize("field, value", [("tolerance_g", 0.0), ("tolerance_g", -1.0), ("start_g", 0.0),
                                          ("max_g", float("nan"))])
def test_search_options_refuse_non_positive_values(field, value):
    with pytest.raises(ValueError, match=field):
        SearchOptions(**{field: value})


def test_probe_duration_is_pulse_plus_settling():
    """The documented rule: start + pulse + max(settle_ms, settle_pulses x pulse)."""
    assert probe_duration_ms(0.5) == pytest.approx(0.5 + 1.5)
    assert probe_duration_ms(4.0) == pytest.approx(4.0 + 2.0)
    assert probe_duration_ms(1.0, start_ms=0.2, settle_ms=0.3, settle_pulses=0.0) == pytest.approx(1.5)


def test_store_keeps_every_line_and_skips_one_cut_short(tmp_path):
    path = tmp_path / "probes.jsonl"
    store = ResultStore(path)
    key = probe_key("abc", 0.5, "positive", 750.0)
    store.put({"key": key, "outcome": "fail", "amplitude_g": 750.0})
    store.put({"key": "other", "outcome": "error", "amplitude_g": 1.0})
    with open(path, "a") as f:
        f.write('{"key": "half a line')   # what a kill during a write leaves
    again = ResultStore(path)
    assert again.get(key)["outcome"] == "fail" and again.get("other") is None
    assert len(again) == 1 and len(again.errors) == 1 and again.skipped_lines == 1
    again.put({"key": "next", "outcome": "pass", "amplitude_g": 2.0})
    assert ResultStore(path).get("next")["outcome"] == "pass"


def test_scenario_hash_ignores_only_the_probe_values():
    a = {"shock_generator": {"amplitude_g": 1.0, "pulse_width_ms": 2.0}, "air_bearing_solver": {"grid": 17}}
    b = {"shock_generator": {"amplitude_g": -5.0, "pulse_width_ms": 2.0}, "air_bearing_solver": {"grid": 17}}
    c = {"shock_generator": {"amplitude_g": 1.0, "pulse_width_ms": 2.0}, "air_bearing_solver": {"grid": 33}}
    leave = ("shock_generator.amplitude_g",)
    assert scenario_hash(a, leave) == scenario_hash(b, leave) != scenario_hash(c, leave)



def _points(options, pulses=(0.2, 1.0, 3.0), signs=("positive", "negative")):
    return [make_point("stand-in", {"x": {}}, "h0", p, s, probe_duration_ms(p), options) for p in pulses for s in signs]


def test_engine_finds_every_points_threshold_and_a_rerun_runs_nothing(client, tmp_path):
    options = SearchOptions(tolerance_g=25.0)
    store = ResultStore(tmp_path / "probes.jsonl")
    points = _points(options)
    stats = run_sweep(client, points, store, SweepSettings(str(tmp_path)), probe=stand_in_probe, progress=None)
    total = sum(len(p.search.probes) for p in points)
    assert stats.run == total and stats.from_store == 0 and stats.errors == 0
    for p in points:
        t = stand_in_threshold_g(p.pulse_ms, p.sign)
        summary = point_summary(p)
        assert summary["status"] == "ok" and summary["mechanism"] == "crush"
        assert summary["critical_g"] < t <= summary["bracket_g"][1]
        assert summary["bracket_g"][1] - summary["critical_g"] <= 25.0
    again = _points(options)
    stats = run_sweep(client, again, ResultStore(tmp_path / "probes.jsonl"), SweepSettings(str(tmp_path)),
                      probe=stand_in_probe, progress=None)
    assert stats.run == 0 and stats.from_store == total
    assert [point_summary(p)["critical_g"] for p in again] == [point_summary(p)["critical_g"] for p in points]


def test_a_store_cut_halfway_runs_only_the_missing_probes(client, tmp_path):
    """What a sweep killed halfway leaves: the first half of its lines. The rerun runs exactly
    the other half and finds the same critical shocks."""
    options = SearchOptions(tolerance_g=25.0)
    path = tmp_path / "probes.jsonl"
    full = _points(options)
    run_sweep(client, full, ResultStore(path), SweepSettings(str(tmp_path)), probe=stand_in_probe, progress=None)
    lines = path.read_text().splitlines()
    kept = len(lines) // 2
    path.write_text("\n".join(lines[:kept]) + "\n")
    resumed = _points(options)
    stats = run_sweep(client, resumed, ResultStore(path), SweepSettings(str(tmp_path)), probe=stand_in_probe,
                      progress=None)
    assert stats.from_store == kept and stats.run == len(lines) - kept
    assert [point_summary(p)["critical_g"] for p in resumed] == [point_summary(p)["critical_g"] for p in full]


def test_parallel_probes_hold_distinct_namespaces_and_domains(client, tmp_path):
    store = ResultStore(tmp_path / "probes.jsonl")
    run_sweep(client, _points(SearchOptions()), store, SweepSettings(str(tmp_path)), probe=stand_in_probe,
              progress=None)
    records = store.records()
    assert len({r["namespace"] for r in records}) == len(records)
    assert all(1 <= r["domain_id"] <= 101 for r in records)


def test_an_errored_probe_is_retried_once_and_never_counted(client, tmp_path):
    store = ResultStore(tmp_path / "probes.jsonl")
    points = _points(SearchOptions(), pulses=(3.0,))   # thresholds 1500 and 1650 G: probes above 1000 G
    stats = run_sweep(client, points, store, SweepSettings(str(tmp_path)), probe=flaky_probe, progress=None)
    assert stats.errors > 0 and len(store.errors) == stats.errors
    for p in points:
        summary = point_summary(p)
        assert summary["status"] == "ok"
        assert summary["critical_g"] < stand_in_threshold_g(p.pulse_ms, p.sign) <= summary["bracket_g"][1]
        assert len(summary["errors"]) == sum(a > 1000.0 for a, _ in p.search.probes)   # one per such probe


def test_a_probe_that_errors_twice_abandons_its_point_with_the_log(client, tmp_path):
    store = ResultStore(tmp_path / "probes.jsonl")
    points = _points(SearchOptions(), pulses=(1.0,), signs=("positive",))
    stats = run_sweep(client, points, store, SweepSettings(str(tmp_path)), probe=broken_probe, progress=None)
    summary = point_summary(points[0])
    assert stats.errors == 2 and stats.run == 0
    assert summary["status"] == "error" and summary["critical_g"] is None and summary["n_probes"] == 0
    assert "/nowhere.log" in summary["abandoned"]
    assert "error" in "\n".join(table_lines([summary]))


@pytest.mark.slow
def test_critical_plot_has_a_panel_per_sign(tmp_path):
    options = SearchOptions()
    points = []
    for label in ("I", "IV"):
        for p in _points(options):
            p.label = label
            while (a := p.search.next_amplitude()) is not None:
                p.search.record(a, a >= stand_in_threshold_g(p.pulse_ms, p.sign) - (100 if label == "IV" else 0))
            points.append(point_summary(p))
    path = write_critical_plot(points, tmp_path)
    assert path.name == "critical_shock.png" and path.stat().st_size > 20_000


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("args, named", [
    (["--set", "air_bearing_solver.no_such_key=1"], "air_bearing_solver.no_such_key"),
    (["--set", "no_node.key=1"], "no_node"),
    (["--pulse-ms", "0.5", "0"], "--pulse-ms"),
    (["--pulse-ms", "-1"], "--pulse-ms"),
    (["--tolerance-g", "0"], "--tolerance-g"),
    (["--tolerance-g", "-5"], "--tolerance-g"),
    (["--scheduler", "tcp://127.0.0.1:{port}"], "--scheduler tcp://127.0.0.1:{port}"),
    (["--scheduler", "ftp://x:1"], "--scheduler ftp://x:1"),
    (["--set", "air_bearing_solver.mode=steady"], "air_bearing_solver.mode"),
    (["--compare", "nolabel"], "--compare"),
])
def test_bad_input_is_one_line_naming_it_exit_2_nothing_started(tmp_path, capsys, args, named):
    """In process (``hdd-sim critical`` is main(argv)): argparse's own errors exit 2 too."""
    from hdd_sim_ros.cli.main import main
    port = _free_port()
    args = [a.format(port=port) for a in args]
    out = tmp_path / "out"
    try:
        code = main(["critical", str(LUMPED), "--out", str(out), *args])
    except SystemExit as exc:   # argparse
        code = exc.code
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, err[-2000:]
    assert named.format(port=port) in err and "Traceback" not in err
    assert len([line for line in lines if "error" in line or "hdd-sim critical:" in line]) == 1, err
    assert not out.exists()   # nothing started: not even the output folder
    assert "dask cluster" not in err


def _studies():
    sys.path.insert(0, str(ROOT / "examples"))
    import critical_shock_studies
    return critical_shock_studies


@pytest.mark.parametrize("study, drive, labels", [
    ("models", "I", ["I", "II", "III", "IV"]), ("tfc", "lumped", ["non-TFC", "TFC"]), ("tfc", "I", ["non-TFC", "TFC"]),
    ("ramps", "lumped", ["no ramp", "rigid ramp", "deformable ramp"])])
def test_example_studies_are_valid_sweeps_of_distinct_scenarios(study, drive, labels):
    """Every variant of every shipped study passes the checks a probe's run would make, and
    each is a different scenario (its own hash)."""
    from hdd_sim_ros.cli import critical
    studies = _studies()
    variants = critical.resolve_variants(studies.parse_critical(studies.study_argv(study, drive)))
    assert [v[0] for v in variants] == labels
    assert len({v[2] for v in variants}) == len(labels)


def test_models_study_runs_the_chosen_models_and_names_an_unknown_one():
    from hdd_sim_ros.cli import critical
    studies = _studies()
    variants = critical.resolve_variants(studies.parse_critical(studies.study_argv("models", "I", models=("IV", "I"))))
    assert [v[0] for v in variants] == ["IV", "I"]
    full = critical.resolve_variants(studies.parse_critical(studies.study_argv("models", "I")))
    assert {v[2] for v in variants} == {full[0][2], full[3][2]}   # the same scenarios as the whole study's
    with pytest.raises(ValueError, match="--models V"):
        studies.study_argv("models", "I", models=("I", "V"))


def test_study_trends_are_judged_from_the_points():
    """The trend statements on a made-up result: I above IV by a constant 200 G, both rising,
    negative above positive at 2 ms, close at 0.5 ms."""
    studies = _studies()
    points = []
    for label, offset in (("I", 200.0), ("IV", 0.0)):
        for sign, extra in (("positive", 0.0), ("negative", 100.0)):
            for pulse, base in ((0.5, 500.0), (2.0, 1000.0)):
                g = base + offset + (extra if pulse >= 2 else 0.0)
                points.append({"label": label, "sign": sign, "pulse_ms": pulse, "status": "ok", "critical_g": g})
    result = {"points": points, "tolerance_g": 25.0, "variants": ["I", "IV"]}
    judged = studies.trends(result, "models")
    assert judged and all(holds for _, holds in judged), judged


@pytest.mark.slow
def test_a_second_sweep_in_a_busy_folder_is_refused(tmp_path):
    import fcntl
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)   # as a running sweep holds it
        proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "critical", str(LUMPED), "--out", str(out)],
                              cwd=ROOT, env=cli_env(), capture_output=True, text=True, timeout=120,
                              stdin=subprocess.DEVNULL)
    assert proc.returncode == 2 and "another sweep is running" in proc.stderr, proc.stderr[-2000:]
    assert not (out / "probes.jsonl").exists()


def test_stale_run_folders_go_and_errored_ones_stay(tmp_path):
    from hdd_sim_ros.sweep.probe import remove_stale_runs
    for name in ("killed_in_flight", "errored"):
        (tmp_path / "runs" / name / "bag").mkdir(parents=True)
    removed = remove_stale_runs(tmp_path, [str(tmp_path / "runs" / "errored")])
    assert [p.name for p in removed] == ["killed_in_flight"]
    assert (tmp_path / "runs" / "errored").is_dir()
