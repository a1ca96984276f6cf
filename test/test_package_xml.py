"""package.xml names every dependency the code imports, by its rosdep key, and nothing else.

The imports are read from the sources (``ast``), so the list cannot drift: a new import
fails here until package.xml has its key (or, for a PyPI-only distribution, until
requirements.txt pins it and package.xml's comment names it); a dependency nothing imports
any more fails too. Scopes: ``setup.py`` -> build tool; the package and ``launch/`` -> exec;
``test/`` and the ``examples/`` the tests run -> test (or exec); ``[sys.executable, "-m", MODULE]`` in
a test counts as an import of MODULE (ruff, colcon).
"""
import ast
import functools
import re
import sys
import xml.etree.ElementTree as ET

import pytest

from conftest import ROOT

PIP = "pip"
"""Marks a distribution without a rosdep key: pinned in requirements.txt, named in package.xml."""

MODULE_KEYS = {
    # module: rosdep key (ROS package or system key), or (PIP, PyPI distribution)
    "setuptools": "python3-setuptools",
    "rclpy": "rclpy",
    "builtin_interfaces": "builtin_interfaces",
    "std_msgs": "std_msgs",
    "std_srvs": "std_srvs",
    "geometry_msgs": "geometry_msgs",
    "sensor_msgs": "sensor_msgs",
    "rosgraph_msgs": "rosgraph_msgs",
    "diagnostic_msgs": "diagnostic_msgs",
    "rcl_interfaces": "rcl_interfaces",
    "ament_index_python": "ament_index_python",
    "launch": "launch",
    "launch_ros": "launch_ros",
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "pytest": "python3-pytest",
    "colcon": "python3-colcon-common-extensions",
    "rosbags": (PIP, "rosbags"),
    "mcap": (PIP, "mcap"),
    "mcap_ros2": (PIP, "mcap-ros2-support"),
    "distributed": (PIP, "distributed"),
    "ruff": (PIP, "ruff"),
}

SCOPES = {
    "build": ["setup.py"],
    "exec": ["hdd_sim_ros", "launch"],
    "test": ["test", "examples"],
}
DEPEND_TAGS = {
    "build": ("buildtool_depend", "build_depend", "depend"),
    "exec": ("exec_depend", "depend"),
    "test": ("test_depend", "exec_depend", "depend"),
}
LOCAL_DIRS = ("test", "examples", "bench", "tools")
"""Folders whose modules import each other by file name (on sys.path in tests and scripts)."""

RUN_AS_MODULE = re.compile(r"""sys\.executable\s*,\s*["']-m["']\s*,\s*["']([A-Za-z_][\w.]*)["']""")
"""``[sys.executable, "-m", MODULE, ...]``: a module a test runs in a subprocess."""


def _sources(scope):
    for entry in SCOPES[scope]:
        path = ROOT / entry
        yield from ([path] if path.is_file() else sorted(path.rglob("*.py")))


def _local_modules():
    names = {"hdd_sim_ros", "bootstrap"}   # bootstrap.py: the checkout's own set-up script
    for folder in LOCAL_DIRS:
        names.update(p.stem for p in (ROOT / folder).rglob("*.py"))
    return names


@functools.lru_cache(maxsize=None)
def imported(scope):
    """{top-level module: first file importing it} of the third-party imports of ``scope``."""
    local = _local_modules()
    found = {}
    for path in _sources(scope):
        text = path.read_text(encoding="utf-8")
        names = [m.group(1) for m in RUN_AS_MODULE.finditer(text)]
        for node in ast.walk(ast.parse(text, str(path))):
            if isinstance(node, ast.Import):
                names.extend(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.append(node.module)
        for name in names:
            top = name.split(".")[0]
            if top not in sys.stdlib_module_names and top not in local:
                found.setdefault(top, path.relative_to(ROOT).as_posix())
    return found


def declared():
    """{tag: set of keys} of package.xml."""
    root = ET.parse(ROOT / "package.xml").getroot()
    out = {}
    for element in root:
        if isinstance(element.tag, str) and element.tag.endswith("depend"):
            out.setdefault(element.tag, set()).add(element.text.strip())
    return out


def _keys(modules):
    return {MODULE_KEYS[m] for m in modules if m in MODULE_KEYS and not isinstance(MODULE_KEYS[m], tuple)}


@pytest.mark.linter
def test_package_xml_is_format_3_with_the_ament_python_build_type():
    root = ET.parse(ROOT / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == "hdd_sim_ros"
    assert root.findtext("export/build_type") == "ament_python"


@pytest.mark.linter
@pytest.mark.parametrize("scope", list(SCOPES))
def test_every_import_has_a_known_rosdep_key_or_pip_pin(scope):
    unknown = {m: f for m, f in imported(scope).items() if m not in MODULE_KEYS}
    assert not unknown, (f"imports without a rosdep key in test_package_xml.MODULE_KEYS: {unknown}; add each with its "
                         "rosdep key (rosdistro rosdep/*.yaml) and put the key in package.xml, or (PIP, distribution) "
                         "when rosdep has none")


@pytest.mark.linter
@pytest.mark.parametrize("scope", list(SCOPES))
def test_package_xml_declares_every_imported_dependency(scope):
    have = set().union(*(declared().get(tag, set()) for tag in DEPEND_TAGS[scope]))
    modules = imported(scope)
    missing = {MODULE_KEYS[m]: f for m, f in modules.items() if MODULE_KEYS.get(m) in _keys(modules) - have}
    assert not missing, f"package.xml lacks <{DEPEND_TAGS[scope][0]}> for {missing} (key: first file importing it)"


@pytest.mark.linter
def test_package_xml_declares_nothing_the_code_does_not_import():
    tags = declared()
    exec_keys = _keys(imported("exec"))
    test_keys = _keys(imported("test")) - exec_keys
    build_keys = _keys(imported("build"))
    stale = {"exec_depend": tags.get("exec_depend", set()) - exec_keys,
             "test_depend": tags.get("test_depend", set()) - test_keys,
             "buildtool_depend": tags.get("buildtool_depend", set()) - build_keys}
    assert not any(stale.values()), f"declared but not imported in its scope (remove, or move): {stale}"


@pytest.mark.linter
def test_pip_only_dependencies_are_pinned_and_named_in_package_xml():
    pins = {re.split(r"[=<>\[ ]", line.strip())[0].lower() for line in (ROOT / "requirements.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")}
    comment = " ".join((ROOT / "package.xml").read_text().split())
    used = set().union(*(imported(scope) for scope in SCOPES))
    for module in sorted(used):
        key = MODULE_KEYS.get(module)
        if isinstance(key, tuple):
            assert key[1].lower() in pins, f"{module}: PyPI distribution {key[1]} is not pinned in requirements.txt"
            assert key[1] in comment, f"{module}: package.xml's comment does not name {key[1]} (installed with pip)"
