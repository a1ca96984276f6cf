"""The package builds with colcon, every installed executable answers ``--help``, and
``colcon test`` runs the package's linters clean.

This reproduces what a ROS 2 user does with the repository::

    mkdir -p ws/src && cp -r <checkout> ws/src/hdd_sim_ros && cd ws
    colcon build --base-paths src
    source install/setup.bash
    ros2 run hdd_sim_ros <node> --help
    colcon test --base-paths src --pytest-args -m linter && colcon test-result --verbose

(``-m linter``: the tests the ROS package templates run, flake8/pep257/copyright, here
through ruff, and the package.xml check; the whole suite is ``bootstrap.py test``.)

without a ROS installation: colcon runs from this interpreter's environment
(``sys.executable -m colcon``, or the ``colcon`` script next to it), the checkout
is copied into a temporary workspace (without ``.venv``, ``.git``, ``bags``,
``build``, ``install`` and ``log``), and instead of sourcing ``setup.bash`` and
calling ``ros2 run`` each script in ``install/hdd_sim_ros/lib/hdd_sim_ros/`` (the
directory ``ros2 run`` searches, set by ``setup.cfg``) is started directly, with
``PYTHONPATH`` pointing at the installed package, so the installed copy is
tested rather than the checkout.

Expected executables: the ``console_scripts`` of ``setup.py`` (the six nodes
and the ``hdd-sim`` command line).
"""
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "hdd_sim_ros"

EXECUTABLES = ("lockstep_clock", "shock_generator", "structural_integrator", "ramp_contact_monitor",
               "bag_recorder", "bag_player", "hdd-sim")
"""The console_scripts of setup.py: NODES plus the hdd-sim command line."""

COPY_EXCLUDES = (".venv", ".git", "bags", "build", "install", "log", "__pycache__", ".pytest_cache",
                 "*.egg-info")
"""Checkout entries not copied into the workspace (environment, VCS, outputs, caches)."""

BUILD_TIMEOUT_S = 300
HELP_TIMEOUT_S = 60


def colcon_command():
    """``[python, -m, colcon]`` for this interpreter, else the colcon script next to it."""
    if importlib.util.find_spec("colcon") is not None:
        return [sys.executable, "-m", "colcon"]
    script = Path(sys.executable).parent / "colcon"
    if script.is_file():
        return [str(script)]
    pytest.fail(f"colcon is not installed for {sys.executable}: neither 'python -m colcon' nor {script} "
                "exists; install colcon-core, colcon-ros and colcon-python-setup-py (requirements.txt)")


def tail(text, lines=60):
    return "\n".join(text.splitlines()[-lines:])


class Workspace:
    """A colcon workspace with the checkout in ``src/hdd_sim_ros``, built once."""

    def __init__(self, root: Path):
        self.root = root
        src = root / "src" / PACKAGE
        shutil.copytree(REPO_ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(*COPY_EXCLUDES))
        cmd = colcon_command() + ["build", "--base-paths", "src"]
        try:
            proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=BUILD_TIMEOUT_S)
            self.returncode = proc.returncode
            self.output = f"$ {' '.join(cmd)}\n{proc.stdout}\n{proc.stderr}"
        except subprocess.TimeoutExpired as exc:
            self.returncode = None
            self.output = (f"$ {' '.join(cmd)}\ntimed out after {BUILD_TIMEOUT_S} s\n"
                           f"{exc.stdout or ''}\n{exc.stderr or ''}")
        self.prefix = root / "install" / PACKAGE
        self.lib_dir = self.prefix / "lib" / PACKAGE
        py = f"python{sys.version_info.major}.{sys.version_info.minor}"
        self.site_packages = self.prefix / "lib" / py / "site-packages"

    @property
    def succeeded(self) -> bool:
        return self.returncode == 0

    def require_build(self):
        if not self.succeeded:
            pytest.fail(f"colcon build failed (exit status {self.returncode}); its output:\n{tail(self.output)}")

    def env(self):
        """Environment with the installed package first on the module search path."""
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(
            [str(self.site_packages)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        return env

    def command(self, script: Path, *args):
        """Run ``script`` directly if its shebang is this interpreter, else via ``sys.executable``."""
        with open(script, "rb") as fh:
            first = fh.readline().decode(errors="replace").strip()
        shebang = first[2:].strip() if first.startswith("#!") else ""
        # compare the paths without resolving symlinks: a venv's python is a symlink to the
        # base interpreter, which does not see the venv's site-packages
        if shebang and os.path.normpath(shebang) == os.path.normpath(sys.executable) and os.access(script, os.X_OK):
            return [str(script), *args]
        return [sys.executable, str(script), *args]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return Workspace(tmp_path_factory.mktemp("colcon") / "ws")


@pytest.mark.slow
def test_colcon_build_succeeds_and_installs_every_executable(workspace):
    workspace.require_build()
    missing = [name for name in EXECUTABLES if not (workspace.lib_dir / name).is_file()]
    found = sorted(p.name for p in workspace.lib_dir.iterdir()) if workspace.lib_dir.is_dir() else []
    assert not missing, (f"executables {missing} are not installed in {workspace.lib_dir} (found {found}); "
                         "check entry_points in setup.py and install_scripts in setup.cfg")
    assert (workspace.prefix / "share" / "ament_index" / "resource_index" / "packages" / PACKAGE).is_file(), \
        "the ament index marker is not installed: ros2 run cannot find the package (setup.py data_files)"
    assert (workspace.prefix / "share" / PACKAGE / "package.xml").is_file()


@pytest.mark.slow
def test_installed_package_is_imported_from_the_install_space(workspace):
    workspace.require_build()
    proc = subprocess.run([sys.executable, "-c", f"import {PACKAGE}.core.integrate.newmark as m; print(m.__file__)"],
                          env=workspace.env(), cwd=workspace.root, capture_output=True, text=True,
                          timeout=HELP_TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr
    imported = Path(proc.stdout.strip()).resolve()
    assert imported.is_relative_to(workspace.site_packages.resolve()), (
        f"{PACKAGE} was imported from {imported}, not from the install space {workspace.site_packages}")


@pytest.mark.slow
def test_launch_file_and_license_are_installed(workspace):
    workspace.require_build()
    share = workspace.prefix / "share" / PACKAGE
    assert (share / "launch" / "hdd_sim.launch.py").is_file(), "setup.py data_files must install launch/"
    assert (share / "LICENSE").is_file()


@pytest.mark.slow
def test_colcon_test_runs_the_linters_clean(workspace):
    """``colcon test`` on the package with the linter selection: every linter ran and passed
    (the junit file colcon leaves counts them; ``colcon test-result`` agrees)."""
    import xml.etree.ElementTree as ET
    workspace.require_build()
    cmd = colcon_command() + ["test", "--base-paths", "src", "--pytest-args", "-m", "linter"]
    proc = subprocess.run(cmd, cwd=workspace.root, capture_output=True, text=True, timeout=BUILD_TIMEOUT_S,
                          stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, f"{' '.join(cmd)} exited {proc.returncode}:\n{tail(proc.stdout + proc.stderr)}"
    junit = workspace.root / "build" / PACKAGE / "pytest.xml"
    assert junit.is_file(), f"colcon test left no {junit}:\n{tail(proc.stdout)}"
    suite = ET.parse(junit).getroot()
    suite = suite if suite.tag == "testsuite" else suite.find("testsuite")
    counts = {k: int(suite.get(k)) for k in ("tests", "failures", "errors", "skipped")}
    failed = [f"{case.get('classname')}.{case.get('name')}: {(bad.get('message') or '')[:500]}"
              for case in suite.iter("testcase") for bad in case if bad.tag in ("failure", "error", "skipped")]
    assert counts["tests"] >= 10 and not failed, (counts, failed)
    names = {case.get("classname").split(".")[-1] for case in suite.iter("testcase")}
    assert {"test_lint", "test_pep257", "test_copyright", "test_package_xml"} <= names, names
    result = subprocess.run(colcon_command() + ["test-result", "--verbose"], cwd=workspace.root, capture_output=True,
                            text=True, timeout=HELP_TIMEOUT_S, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, tail(result.stdout + result.stderr)


@pytest.mark.slow
@pytest.mark.parametrize("name", EXECUTABLES)
def test_installed_executable_prints_usage_with_help(workspace, name):
    workspace.require_build()
    script = workspace.lib_dir / name
    assert script.is_file(), f"{script} is not installed"
    cmd = workspace.command(script, "--help")
    try:
        proc = subprocess.run(cmd, env=workspace.env(), cwd=workspace.root, capture_output=True, text=True,
                              timeout=HELP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{name} --help did not exit within {HELP_TIMEOUT_S} s "
                    "(--help must print the usage and exit without spinning a node)")
    assert proc.returncode == 0, (f"{name} --help exited with status {proc.returncode}:\n"
                                  f"stdout:\n{tail(proc.stdout)}\nstderr:\n{tail(proc.stderr)}")
    assert "usage" in proc.stdout.lower(), f"{name} --help printed no usage text:\n{tail(proc.stdout)}"
