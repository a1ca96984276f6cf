"""Docstrings follow PEP 257 as far as ament_pep257 checks them (its ruff equivalent).

ament_pep257 (the ROS python package template's ``test_pep257.py``) runs pydocstyle with the
pep257 convention and ignores D100-D107 (missing docstrings), D203, D212 and D404. This runs
the same rules through ruff's pydocstyle port (``D``), minus five the code base has not taken
up, each for its reason:

- D205 / D209: summaries wrap over two lines and the closing quotes end the last line (the
  numpydoc-light style of ../shared/STYLE.md, hundreds of docstrings);
- D400 / D401 / D403: the summary's mood, period and capital are left to the authors, as
  ruff.toml leaves taste (a summary may start with a lowercase name, ``argv that ...``);
- D208: usage lines indented inside a module docstring are literal blocks (cli/steady.py).
"""
import subprocess
import sys

import pytest

from conftest import ROOT

AMENT_PEP257_IGNORE = ["D100", "D101", "D102", "D103", "D104", "D105", "D106", "D107", "D203", "D212", "D404"]
"""ament_pep257's default --ignore list."""

PEP257_CONVENTION_OFF = ["D213", "D214", "D215", "D405", "D406", "D407", "D408", "D409", "D410", "D411", "D413",
                         "D415", "D416", "D417"]
"""Rules outside pydocstyle's pep257 convention (numpy/google section rules and the D212/D213 pair)."""

NOT_TAKEN_UP = ["D205", "D209", "D400", "D401", "D403", "D208"]
"""The module docstring says why."""


@pytest.mark.linter
def test_docstrings_pass_pep257_checks():
    ignore = ",".join(AMENT_PEP257_IGNORE + PEP257_CONVENTION_OFF + NOT_TAKEN_UP)
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "concise",
                           "--select", "D", "--ignore", ignore, "."],
                          cwd=ROOT, capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stdout + proc.stderr
