"""The package layout's rules (../shared/DESIGN.md, "Layers"), checked by walking every
import statement of every module, function-level imports included:

* ``hdd_sim_ros.core`` uses the standard library, numpy and scipy only (and PyYAML in the
  one module that reads the slider design format), and nothing of the package outside the
  core but the unit constants: no rclpy, no participants, nodes, lockstep or CLI;
* ``core.structure`` and ``core.airbearing`` never import each other: what joins them lives
  in ``core.coupled``;
* no module imports another module's private (``_name``) objects.
"""
import ast
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "hdd_sim_ros"
CORE_THIRD_PARTY = {"numpy", "scipy"}
YAML_ALLOWED = {  # the one YAML reader of every configuration file; the slider writer
    "core/config/yaml12.py", "core/airbearing/design/slider_file.py"}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        parts = ["hdd_sim_ros", *path.relative_to(PACKAGE).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield rel, ".".join(parts), path


def _imports(path, module):
    """(imported module, [names]) of every import statement, relative ones resolved."""
    tree = ast.parse(path.read_text(), str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, []
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            yield base, [a.name for a in node.names]


MODULES = list(_modules())
CORE = [(rel, mod, path) for rel, mod, path in MODULES if mod.startswith("hdd_sim_ros.core")]


@pytest.mark.parametrize("rel, module, path", CORE, ids=[m[0] for m in CORE])
def test_core_imports_only_numpy_scipy_and_itself(rel, module, path):
    for imported, _ in _imports(path, module):
        top = imported.split(".")[0]
        if top == "hdd_sim_ros":
            assert imported.startswith("hdd_sim_ros.core") or imported == "hdd_sim_ros.units", \
                f"{rel} imports {imported}: the core imports no adapter"
        elif top == "yaml":
            assert rel in YAML_ALLOWED, f"{rel} imports yaml"
        else:
            assert top in sys.stdlib_module_names or top in CORE_THIRD_PARTY or top == "__future__", \
                f"{rel} imports {imported}: the core is numpy/scipy only"


@pytest.mark.parametrize("one, other", [("structure", "airbearing"), ("airbearing", "structure")])
def test_structure_and_air_bearing_never_import_each_other(one, other):
    offenders = [f"{rel} -> {imported}" for rel, module, path in CORE if module.startswith(f"hdd_sim_ros.core.{one}")
                 for imported, _ in _imports(path, module) if imported.startswith(f"hdd_sim_ros.core.{other}")]
    assert not offenders, f"core.{one} imports core.{other} (join them in core.coupled): {offenders}"


def test_no_module_imports_private_names_of_another():
    offenders = [f"{rel}: {name} from {imported}" for rel, module, path in MODULES
                 for imported, names in _imports(path, module) if imported != module and imported.startswith("hdd_sim_ros")
                 for name in names if name.startswith("_") and not name.startswith("__")]
    assert not offenders, f"private names used across modules: {offenders}"
