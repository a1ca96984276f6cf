"""The launch files start exactly the nodes, parameters and remappings the launcher starts.

Each is compared with the launcher's own process list (``launcher.process_plan``: the argv
``run_processes`` hands to Popen, read back with rcl's ``--ros-args`` rules), not with a copy:

- ``hdd-sim run SCENARIO --print-launch``: its XML read with the ROS 2 XML launch rules
  (``<node namespace>``, ``<param from>``, ``<param name value [value-sep]>``, ``<remap>``,
  ``$(var NAME)`` from the ``<arg>`` defaults, the type inference of the launch docs);
- ``launch/hdd_sim.launch.py``: run with stand-ins for ``launch`` and ``launch_ros`` (not
  installed here) that record the actions it makes.

The one difference allowed: the clock's supervision parameters (``launcher.SUPERVISION_PARAMS``:
its result and heartbeat files, read only by the launcher). Every scenario in config/scenarios.
"""
import ast
import importlib.util
import re
import sys
import types
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from conftest import ROOT
from hdd_sim_ros import launcher
from hdd_sim_ros import scenario as scn

SCENARIOS = sorted((ROOT / "config" / "scenarios").glob("*.yaml"))
NAMESPACE = "/launch_check"
LAUNCH_FILE = ROOT / "launch" / "hdd_sim.launch.py"


def console_scripts():
    """{executable: "module:function"} of setup.py's NODES (what ``ros2 run`` starts)."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "NODES":
            return ast.literal_eval(node.value)
    raise AssertionError("setup.py has no NODES")


def started_by_launcher(scenario_path, run_dir, only=None):
    """{node: what it is started with} from the launcher's own process plan."""
    scenario = scn.load(scenario_path)
    plan = launcher.process_plan(scenario, Path(run_dir) / "bag", NAMESPACE, only=only)
    entry_points = {target.split(":")[0]: name for name, target in console_scripts().items()}
    out = {}
    for name, argv in plan.commands.items():
        assert argv[1] == "-m", argv
        started = {"executable": entry_points[argv[2]], "params": {}, "remaps": {}}
        ros = argv[argv.index("--ros-args") + 1:]
        for flag, value in zip(ros[::2], ros[1::2]):
            if flag == "--params-file":
                started["params_file"] = yaml.safe_load(Path(value).read_text())
            elif flag == "-r" and value.startswith("__ns:="):
                started["namespace"] = value.split(":=", 1)[1]
            elif flag == "-r":
                source, target = value.split(":=", 1)
                started["remaps"][source] = target
            elif flag == "-p":
                key, text = value.split(":=", 1)
                started["params"][key] = yaml.safe_load(text)   # rcl reads -p values as YAML
            else:
                raise AssertionError(f"unexpected --ros-args item {flag} {value}")
        if name == launcher.CLOCK:
            for key in launcher.SUPERVISION_PARAMS:
                started["params"].pop(key)
        started["ends_run"] = name == launcher.CLOCK
        out[name] = started
    return out


def _typed(text):
    """A launch XML attribute value by the launch docs' type inference rules."""
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    if text in ("true", "false", "True", "False"):
        return text.lower() == "true"
    return text[1:-1] if len(text) >= 2 and text[0] == text[-1] == "'" else text


def started_by_xml(text):
    root = ET.fromstring(text)
    args = {arg.get("name"): arg.get("default") for arg in root.findall("arg")}

    def sub(value):
        return re.sub(r"\$\(var (\w+)\)", lambda m: args[m.group(1)], value)

    out = {}
    for node in root.findall("node"):
        assert node.get("pkg") == "hdd_sim_ros" and node.get("name") == node.get("exec")
        started = {"executable": node.get("exec"), "namespace": sub(node.get("namespace")) or "/", "params": {},
                   "remaps": {r.get("from"): sub(r.get("to")) for r in node.findall("remap")},
                   "ends_run": node.get("on_exit") == "shutdown"}
        for param in node.findall("param"):
            if param.get("from") is not None:
                started["params_file"] = yaml.safe_load(Path(sub(param.get("from"))).read_text())
                continue
            value, sep = sub(param.get("value")), param.get("value-sep")
            started["params"][param.get("name")] = [_typed(v) for v in value.split(sep)] if sep else _typed(value)
        out[node.get("name")] = started
    return out


class Recorded:
    """A stand-in for a launch action or substitution: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class LaunchConfiguration(Recorded):
    def perform(self, context):
        return context.launch_configurations[self.args[0]]


def launch_stand_ins():
    """Modules ``launch``, ``launch.actions``, ``launch.substitutions``, ``launch_ros.actions``,
    ``launch_ros.substitutions`` with recording classes."""
    modules = {name: types.ModuleType(name) for name in
               ("launch", "launch.actions", "launch.substitutions", "launch_ros", "launch_ros.actions",
                "launch_ros.substitutions")}
    modules["launch"].LaunchDescription = Recorded
    for name in ("DeclareLaunchArgument", "OpaqueFunction", "Shutdown"):
        setattr(modules["launch.actions"], name, type(name, (Recorded,), {}))
    modules["launch.substitutions"].LaunchConfiguration = LaunchConfiguration
    modules["launch.substitutions"].PathJoinSubstitution = type("PathJoinSubstitution", (Recorded,), {})
    modules["launch_ros.actions"].Node = type("Node", (Recorded,), {})
    modules["launch_ros.substitutions"].FindPackageShare = type("FindPackageShare", (Recorded,), {})
    return modules


def started_by_launch_py(monkeypatch, scenario_path, run_dir, only=""):
    for name, module in launch_stand_ins().items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location("hdd_sim_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    actions = description.args[0]
    arguments = {a.args[0]: a.kwargs["default_value"] for a in actions if type(a).__name__ == "DeclareLaunchArgument"}
    assert set(arguments) == {"scenario", "namespace", "run_dir", "set", "only"}
    opaque = [a for a in actions if type(a).__name__ == "OpaqueFunction"]
    assert len(opaque) == 1
    context = types.SimpleNamespace(launch_configurations={
        **arguments, "scenario": str(scenario_path), "namespace": NAMESPACE, "run_dir": str(run_dir), "only": only})
    out = {}
    for node in opaque[0].kwargs["function"](context):
        kw = node.kwargs
        params_file, own = kw["parameters"]
        out[kw["name"]] = {"executable": kw["executable"], "namespace": kw["namespace"] or "/",
                           "params_file": yaml.safe_load(Path(params_file).read_text()), "params": dict(own),
                           "remaps": dict(kw["remappings"]), "ends_run": type(kw["on_exit"]).__name__ == "Shutdown"}
        assert kw["package"] == "hdd_sim_ros" and kw["name"] == kw["executable"]
    return out


def _assert_same(launch, started):
    assert list(launch) == list(started), "nodes (in start order) differ"
    for name in started:
        assert launch[name] == started[name], name


@pytest.mark.parametrize("scenario_path", SCENARIOS, ids=lambda p: p.stem)
def test_print_launch_starts_what_the_launcher_starts(cli_here, tmp_path, scenario_path):
    proc = cli_here(["run", scenario_path, "--print-launch", "--bag", tmp_path / "run", "--namespace", NAMESPACE])
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "run" / "launch.xml").read_text() == proc.stdout
    _assert_same(started_by_xml(proc.stdout), started_by_launcher(scenario_path, tmp_path / "run"))


@pytest.mark.parametrize("scenario_path", SCENARIOS, ids=lambda p: p.stem)
def test_python_launch_file_starts_what_the_launcher_starts(monkeypatch, tmp_path, scenario_path):
    launched = started_by_launch_py(monkeypatch, scenario_path, tmp_path / "run")
    _assert_same(launched, started_by_launcher(scenario_path, tmp_path / "run"))


def test_only_restricts_the_launch_files_and_the_launcher_alike(cli_here, monkeypatch, tmp_path):
    only = "shock_generator,ramp_contact_monitor"
    scenario_path = ROOT / "config" / "scenarios" / "default_shock.yaml"
    proc = cli_here(["run", scenario_path, "--print-launch", "--bag", tmp_path / "xml", "--namespace", NAMESPACE,
                     "--only", only])
    assert proc.returncode == 0, proc.stderr
    started = started_by_launcher(scenario_path, tmp_path / "xml", only=tuple(only.split(",")))
    assert list(started) == only.split(",")
    _assert_same(started_by_xml(proc.stdout), started)
    _assert_same(started_by_launch_py(monkeypatch, scenario_path, tmp_path / "py", only=only),
                 started_by_launcher(scenario_path, tmp_path / "py", only=tuple(only.split(","))))


def test_launch_file_is_installed_by_setup_py():
    text = (ROOT / "setup.py").read_text()
    assert 'share/{PACKAGE}/launch", glob("launch/*.launch.py")' in text
    assert LAUNCH_FILE.name.endswith(".launch.py")
