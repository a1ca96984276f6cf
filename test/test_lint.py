"""The code base passes ruff (rules in ruff.toml: the flake8 of the ROS package templates' ament
tests, as ruff) and every docstring example runs as written."""
import doctest
import importlib
import subprocess
import sys

import pytest

from conftest import ROOT

PACKAGE = ROOT / "hdd_sim_ros"
DOCTESTED = sorted(".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
                   for path in PACKAGE.rglob("*.py") if ">>> " in path.read_text(encoding="utf-8"))


@pytest.mark.linter
def test_ruff_check_passes():
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "concise", "."],
                          cwd=ROOT, capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_some_modules_have_doctests():
    assert "hdd_sim_ros.core.shock" in DOCTESTED and len(DOCTESTED) >= 3, DOCTESTED


@pytest.mark.parametrize("name", DOCTESTED)
def test_module_doctests_pass(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed (see stdout)"
